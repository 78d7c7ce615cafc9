#pragma once
// Which code a result came from: written into summary.json ("build") next to the resolved
// scene, so that a run can be repeated with the same code. Filled in at build time
// (core/cmake/build_info.cmake).

namespace fctlab {

struct BuildInfo {
  const char* version;     ///< project version (CMakeLists.txt)
  const char* commit;      ///< `git describe --always --dirty` of the source tree at build time
  const char* compiler;    ///< compiler id and version
  const char* build_type;  ///< CMAKE_BUILD_TYPE
};

const BuildInfo& build_info();

}  // namespace fctlab
