#include "gpt/gptd/dds_module.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <string>
#include <vector>

namespace gpt::gptd {

std::vector<std::string> dds_module_candidates(const std::string& exe_dir) {
  const std::string base = exe_dir.empty() ? std::string(".") : exe_dir;
  std::vector<std::string> out;
  for (const char* rel : {GPT_DDS_MODULE_FROM_BIN, GPT_DDS_MODULE_BUILD_FROM_BIN}) {
    const std::string p = (std::filesystem::path(base) / rel / "gptd_dds.so").lexically_normal().string();
    bool seen = false;
    for (const std::string& q : out) seen = seen || q == p;
    if (!seen) out.push_back(p);
  }
  return out;
}

std::string exe_directory() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? std::string(".") : p.substr(0, slash);
}

gpt::dds::DaemonModuleOpen load_dds_module(std::string& error, std::string* loaded_from) {
  error.clear();
  for (const std::string& path : dds_module_candidates(exe_directory())) {
    if (access(path.c_str(), F_OK) != 0) {
      error += (error.empty() ? "" : "; ") + path + ": not found";
      continue;
    }
    // RTLD_LOCAL: the module's libraries (Cyclone DDS, OpenSSL) do not join
    // the global symbol scope; RTLD_NOW: a missing symbol fails here, at
    // start-up, not in a DDS thread later.
    void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) {
      const char* why = dlerror();
      error += (error.empty() ? "" : "; ") + std::string(why != nullptr ? why : path + ": dlopen failed");
      continue;
    }
    void* sym = dlsym(h, gpt::dds::kDaemonModuleEntry);
    if (sym == nullptr) {
      error += (error.empty() ? "" : "; ") + path + ": no entry point " + gpt::dds::kDaemonModuleEntry +
               " (a module of another build of gptd?)";
      dlclose(h);
      continue;
    }
    if (loaded_from != nullptr) *loaded_from = path;
    error.clear();
    return reinterpret_cast<gpt::dds::DaemonModuleOpen>(sym);
  }
  return nullptr;
}

}  // namespace gpt::gptd
