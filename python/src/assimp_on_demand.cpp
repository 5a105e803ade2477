// libassimp loaded by the module's first FBX, glTF or Collada read, not by `import keypose`.
//
// Why: linked as a library the module needs, libassimp.so.5 and the libraries it needs in turn
// (libdraco, libminizip) were loaded and relocated by every `import keypose`, about half of the
// extension's load time (docs/python.md, "Start-up"), although a script that reads BVH or AMC files
// never calls them. The keypose CLI links libassimp as before.
//
// How: the library's scene reader (src/io/scene_reader.cpp) calls the eleven functions of
// libassimp defined below. The module defines them itself, each forwarding to libassimp's own
// function of the same symbol, which the first call loads (dlopen) and looks up (dlsym). The
// module is linked with --as-needed (python/CMakeLists.txt), so that libassimp, whose functions
// the module then defines, is not among the libraries it needs; should the reader come to call a
// twelfth, the linker takes it from libassimp, which is then loaded at import again (the module
// works as before; test_import_does_not_load_assimp fails and names it). Each forwarder calls
// the function as the Itanium C++ ABI of GCC and Clang passes a member function's arguments: the
// object first, then the arguments; none of these returns a class by value.
//
// The library, once loaded, stays loaded until the process ends, as a library the module needed
// would: the module's one piece of process-wide state, set once (a function-local static, so
// threads reading their first scene at once load it once), with all eleven functions looked up
// at once. When it cannot be loaded, or lacks one, the read fails with keypose.Error naming it
// (the reader turns the exception of the importer's constructor into its error); the destructor
// and operator delete run only after a constructor or operator new succeeded, so never throw.

#include <dlfcn.h>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>

#ifndef KEYPOSE_ASSIMP_SONAME
#error "KEYPOSE_ASSIMP_SONAME: the file name libassimp is loaded by (python/CMakeLists.txt)"
#endif

namespace {

using Assimp::Importer;
using Assimp::IOSystem;

// libassimp's functions, in the calling convention of their symbols: the object first.
struct AssimpFunctions {
  void (*construct)(Importer*) = nullptr;
  void (*destroy)(Importer*) = nullptr;
  void (*set_io_handler)(Importer*, IOSystem*) = nullptr;
  bool (*set_property_integer)(Importer*, const char*, int) = nullptr;
  const aiScene* (*read_file)(Importer*, const char*, unsigned int) = nullptr;
  const aiScene* (*read_file_from_memory)(Importer*, const void*, size_t, unsigned int,
                                          const char*) = nullptr;
  const char* (*error_string)(const Importer*) = nullptr;
  bool (*compare_paths)(const IOSystem*, const char*, const char*) = nullptr;
  const std::string& (*current_directory)(const IOSystem*) = nullptr;
  void* (*allocate)(size_t) = nullptr;
  void (*release)(void*) = nullptr;
};

struct LoadedAssimp {
  AssimpFunctions functions;
  std::string error;  // why it could not be loaded; empty: every function found
};

template <class Function>
void look_up(void* library, const char* symbol, Function& function, std::string& error) {
  void* address = dlsym(library, symbol);
  if (address == nullptr && error.empty())
    error = std::string("no ") + symbol +
            " in " KEYPOSE_ASSIMP_SONAME " (not the libassimp keypose was built with?)";
  function =
      reinterpret_cast<Function>(address);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast): dlsym's
}

const LoadedAssimp& loaded_assimp() noexcept {
  static const LoadedAssimp loaded = [] {
    LoadedAssimp out;
    void* library = dlopen(KEYPOSE_ASSIMP_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      const char* why = dlerror();
      out.error = std::string("cannot load " KEYPOSE_ASSIMP_SONAME " (FBX, glTF and Collada input): ") +
                  (why != nullptr ? why : "unknown error");
      return out;
    }
    AssimpFunctions& f = out.functions;
    look_up(library, "_ZN6Assimp8ImporterC1Ev", f.construct, out.error);
    look_up(library, "_ZN6Assimp8ImporterD1Ev", f.destroy, out.error);
    look_up(library, "_ZN6Assimp8Importer12SetIOHandlerEPNS_8IOSystemE", f.set_io_handler, out.error);
    look_up(library, "_ZN6Assimp8Importer18SetPropertyIntegerEPKci", f.set_property_integer, out.error);
    look_up(library, "_ZN6Assimp8Importer8ReadFileEPKcj", f.read_file, out.error);
    look_up(library, "_ZN6Assimp8Importer18ReadFileFromMemoryEPKvmjPKc", f.read_file_from_memory, out.error);
    look_up(library, "_ZNK6Assimp8Importer14GetErrorStringEv", f.error_string, out.error);
    look_up(library, "_ZNK6Assimp8IOSystem12ComparePathsEPKcS2_", f.compare_paths, out.error);
    look_up(library, "_ZNK6Assimp8IOSystem16CurrentDirectoryB5cxx11Ev", f.current_directory, out.error);
    look_up(library, "_ZN6Assimp6Intern22AllocateFromAssimpHeapnwEm", f.allocate, out.error);
    look_up(library, "_ZN6Assimp6Intern22AllocateFromAssimpHeapdlEPv", f.release, out.error);
    return out;
  }();
  return loaded;
}

// The functions, loading libassimp on the first call; throws where the constructor and operator new
// may (std::runtime_error: the scene reader's located error).
const AssimpFunctions& assimp() {
  const LoadedAssimp& loaded = loaded_assimp();
  if (!loaded.error.empty()) throw std::runtime_error(loaded.error);
  return loaded.functions;
}

// The same for the functions that run only on what a constructor or operator new made: loaded then.
const AssimpFunctions& assimp_loaded() noexcept { return loaded_assimp().functions; }

}  // namespace

Assimp::Importer::Importer() { assimp().construct(this); }

Assimp::Importer::~Importer() { assimp_loaded().destroy(this); }

void Assimp::Importer::SetIOHandler(IOSystem* pIOHandler) {
  assimp_loaded().set_io_handler(this, pIOHandler);
}

bool Assimp::Importer::SetPropertyInteger(const char* szName, int iValue) {
  return assimp_loaded().set_property_integer(this, szName, iValue);
}

const aiScene* Assimp::Importer::ReadFile(const char* pFile, unsigned int pFlags) {
  return assimp_loaded().read_file(this, pFile, pFlags);
}

const aiScene* Assimp::Importer::ReadFileFromMemory(const void* pBuffer, size_t pLength, unsigned int pFlags,
                                                    const char* pHint) {
  return assimp_loaded().read_file_from_memory(this, pBuffer, pLength, pFlags, pHint);
}

const char* Assimp::Importer::GetErrorString() const { return assimp_loaded().error_string(this); }

bool Assimp::IOSystem::ComparePaths(const char* one, const char* second) const {
  return assimp_loaded().compare_paths(this, one, second);
}

const std::string& Assimp::IOSystem::CurrentDirectory() const {
  return assimp_loaded().current_directory(this);
}

// operator new may come first (an IOSystem made before the importer): it loads.
void* Assimp::Intern::AllocateFromAssimpHeap::operator new(size_t num_bytes) {
  return assimp().allocate(num_bytes);
}

void Assimp::Intern::AllocateFromAssimpHeap::operator delete(void* data) { assimp_loaded().release(data); }
