"""Shared set-up of the analysis tests: the build tree's gpt_analysis package and tools.

ctest sets GPT_BUILD_DIR and GPT_SOURCE_DIR; run by hand, the default is <repo>/build."""
import os
import subprocess
import sys

import pytest

SOURCE_DIR = os.environ.get("GPT_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD_DIR = os.environ.get("GPT_BUILD_DIR") or os.path.join(SOURCE_DIR, "build")
PKG_DIR = os.path.join(BUILD_DIR, "share", "gptd", "python")
if not os.path.isdir(os.path.join(PKG_DIR, "gpt_analysis")):
    # Not built yet: test the source tree's package.
    PKG_DIR = os.path.join(SOURCE_DIR, "tools", "analysis")
sys.path.insert(0, PKG_DIR)
sys.path.insert(0, os.path.dirname(__file__))


def tool(name):
    return os.path.join(BUILD_DIR, "bin", name)


@pytest.fixture
def run_tool():
    def run(name, *args, env=None):
        path = tool(name)
        if not os.access(path, os.X_OK):
            pytest.skip(f"{path} not built (build the project first)")
        e = dict(os.environ)
        e.pop("GPT_RECORDING_SCHEMA", None)
        if env:
            e.update(env)
        return subprocess.run([path, *args], capture_output=True, text=True, env=e)
    return run


def pytest_configure(config):
    config.addinivalue_line("markers", "integration: runs build/bin/gptd --sim --fast on shipped scenarios")
