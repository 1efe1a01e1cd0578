#include "module_loader.h"

#include <dlfcn.h>
#include <link.h>

#include <cstdlib>
#include <map>
#include <mutex>
#include <system_error>

#include "vxp/formats/error.h"

namespace vxp::modules {

namespace {

// The folder of the object this code is linked into (the executable, or a module that loads another).
std::filesystem::path own_folder() {
  Dl_info info{};
  link_map* map = nullptr;
  const bool found =
      dladdr1(reinterpret_cast<void*>(&own_folder), &info, reinterpret_cast<void**>(&map), RTLD_DL_LINKMAP) != 0;
  // A shared object: the path it was opened by (load_module() opens modules by absolute path).
  if (found && map && map->l_name && map->l_name[0]) return std::filesystem::path(map->l_name).parent_path();
  // The main program. /proc/self/exe names it, unless the program was started through the dynamic loader
  // (`ld-linux-x86-64.so.2 --library-path ... vxp`, as the GPU bundle starts it): then it names the loader, and
  // the path the loader was given is the one dladdr reports for the program.
  std::error_code error;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
  const std::string name = exe.filename().string();
  const bool is_loader = name.rfind("ld-", 0) == 0 && name.find(".so") != std::string::npos;
  if (!error && !is_loader) return exe.parent_path();
  if (found && info.dli_fname && info.dli_fname[0])
    return std::filesystem::absolute(info.dli_fname, error).parent_path();
  return {};
}

}  // namespace

std::vector<std::filesystem::path> module_search_dirs() {
  if (const char* dir = std::getenv("VXP_MODULE_DIR"); dir && dir[0]) return {dir};
  const std::filesystem::path here = own_folder();
  if (here.empty()) return {};
  return {here, (here / VXP_MODULE_INSTALL_SUBDIR).lexically_normal()};
}

const ModuleHeader& load_module(const ModuleSpec& spec) {
  static std::mutex mutex;
  static std::map<std::string, const ModuleHeader*> loaded;
  const std::lock_guard lock(mutex);
  if (auto it = loaded.find(spec.file); it != loaded.end()) return *it->second;

  const std::string needs = std::string(spec.purpose) + " need the module " + spec.file + ", which ";
  std::string tried;
  for (const auto& dir : module_search_dirs()) {
    const std::filesystem::path path = dir / spec.file;
    std::error_code error;
    if (!std::filesystem::exists(path, error)) {
      tried += (tried.empty() ? "" : ", ") + path.string();
      continue;
    }
    // Found: a file that does not load (a library of its own missing, say) is the answer, not a reason to look on.
    // RTLD_LAZY as the dynamic loader does for the program's own libraries: RTLD_NOW would bind every symbol of
    // OpenImageIO's 260 libraries at once (measured: a PNG write 0.3 s slower than with the library linked).
    void* handle = ::dlopen(path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) throw Error(ErrorKind::environment, needs + "could not be loaded: " + ::dlerror());
    using Entry = const ModuleHeader* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, spec.entry));
    if (!entry) throw Error(ErrorKind::environment, needs + "has no entry point " + spec.entry + ": " + path.string());
    const ModuleHeader* table = entry();
    if (!table || table->abi != spec.abi || table->size != spec.size)
      throw Error(ErrorKind::environment, needs + "is of another build (ABI " + std::to_string(table ? table->abi : 0) +
                                              ", this vxp needs " + std::to_string(spec.abi) + "): " + path.string());
    loaded.emplace(spec.file, table);
    return *table;
  }
  throw Error(ErrorKind::environment, needs + "is not there (looked for " +
                                          (tried.empty() ? std::string("no folder") : tried) +
                                          "; $VXP_MODULE_DIR names another folder)");
}

}  // namespace vxp::modules
