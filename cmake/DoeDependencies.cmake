# Finds every Debian 12 package doe uses (installed by tools/setup.sh).
# Names and targets as they work on Debian 12; see README "Dependencies".

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d objdetect video)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# core: PNG encoding and decoding of the datasets (libdeflate-dev, libisal-dev; see core/png_writer.h)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)  # target: PkgConfig::LIBDEFLATE
pkg_check_modules(LIBISAL REQUIRED IMPORTED_TARGET libisal)  # target: PkgConfig::LIBISAL (Intel ISA-L igzip)

if(DOE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)  # Debian's librapidcheck-dev; targets rapidcheck, rapidcheck_gtest (tests/property)
endif()
if(DOE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# sim
find_package(embree 3 REQUIRED)      # target: embree; header <embree3/rtcore.h>
find_package(TBB REQUIRED)           # target: TBB::tbb
find_package(yaml-cpp REQUIRED)      # target: yaml-cpp
find_package(assimp REQUIRED)        # target: assimp::assimp (reports 5.2.4 for Debian's 5.2.5)

# slam
find_package(Ceres 2 REQUIRED)       # target: Ceres::ceres (local bundle adjustment)

# The OSMesa renderer backend (optional): libOSMesa alone, never GLVND's libGL - libOSMesa exports the
# gl* entry points itself. Without it the backend is left out and `--backend osmesa` says so.
# Headers: <GL/osmesa.h> (libosmesa6-dev), <GL/gl.h> and <GL/glext.h> (libgl-dev).
option(DOE_WITH_OSMESA "Build the osmesa renderer backend when OSMesa is found" ON)
if(DOE_WITH_OSMESA)
  find_package(PkgConfig)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
  endif()
endif()
if(TARGET PkgConfig::OSMESA)
  message(STATUS "OSMesa ${OSMESA_VERSION} found: the osmesa renderer backend is built")
elseif(DOE_WITH_OSMESA)
  message(STATUS "OSMesa not found (Debian: libosmesa6-dev): the osmesa renderer backend is left out")
else()
  message(STATUS "DOE_WITH_OSMESA is off: the osmesa renderer backend is left out")
endif()
