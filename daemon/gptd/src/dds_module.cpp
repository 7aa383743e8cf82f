#include "gpt/gptd/dds_module.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace gpt::gptd {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> candidates() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path base = ec ? fs::path(".") : exe.parent_path();
  std::vector<std::string> out;
  for (const char* rel : {GPT_DDS_MODULE_FROM_BIN, GPT_DDS_MODULE_BUILD_FROM_BIN}) {
    const std::string p = (base / rel / "gptd_dds.so").lexically_normal().string();
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
  return out;
}

}  // namespace

gpt::dds::DaemonModuleOpen load_dds_module(std::string& error) {
  error.clear();
  const auto failed = [&error](const std::string& why) { error += (error.empty() ? "" : "; ") + why; };
  for (const std::string& path : candidates()) {
    if (access(path.c_str(), F_OK) != 0) {
      failed(path + ": not found");
      continue;
    }
    // RTLD_LOCAL: the module's libraries (Cyclone DDS, OpenSSL) do not join
    // the global symbol scope; RTLD_NOW: a missing symbol fails here, at
    // start-up, not in a DDS thread later.
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) {
      const char* why = dlerror();
      failed(why != nullptr ? std::string(why) : path + ": dlopen failed");
      continue;
    }
    void* sym = dlsym(h, gpt::dds::kDaemonModuleEntry);
    if (sym == nullptr) {
      failed(path + ": no entry point " + gpt::dds::kDaemonModuleEntry + " (a module of another build of gptd?)");
      dlclose(h);
      continue;
    }
    error.clear();
    return reinterpret_cast<gpt::dds::DaemonModuleOpen>(sym);
  }
  return nullptr;
}

}  // namespace gpt::gptd
