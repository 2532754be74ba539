# dynstab: dynamic-stability test simulator. Top-level build.
# One static library per folder (facilities, sid, stdlib) and the dynstab
# executable from interp/. Sources are globbed per folder so that adding a
# concept is adding a file; re-run cmake after adding one.
cmake_minimum_required(VERSION 3.25)
project(dynstab VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DYNSTAB_WERROR   "Treat warnings as errors (on under CI)" OFF)
option(DYNSTAB_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(DYNSTAB_MPI      "Distribute campaigns with MPI when found" ON)
option(DYNSTAB_ASSERTS  "Keep assert() in optimised builds (the engines' invariants)" ON)
if(DEFINED ENV{CI})
  set(DYNSTAB_WERROR ON)
endif()
# CMake's Release and RelWithDebInfo add -DNDEBUG, which would compile out
# the invariants the tests are meant to exercise (docs/contributing.md).
if(DYNSTAB_ASSERTS)
  foreach(flags CMAKE_C_FLAGS_RELEASE CMAKE_C_FLAGS_RELWITHDEBINFO CMAKE_C_FLAGS_MINSIZEREL)
    string(REGEX REPLACE "(^| )[-/]DNDEBUG( |$)" " " ${flags} "${${flags}}")
  endforeach()
endif()

add_compile_options(-Wall -Wextra -Wshadow -Wno-unused-parameter -Wstrict-prototypes)
add_compile_definitions(_POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
if(DYNSTAB_WERROR)
  # The flow-sensitive string-length heuristics (format-truncation,
  # stringop-*) change with gcc's inlining decisions, so one build machine
  # warns where another does not; they stay warnings, everything else fails.
  add_compile_options(-Werror -Wno-error=format-truncation -Wno-error=stringop-truncation
                      -Wno-error=stringop-overread -Wno-error=stringop-overflow)
endif()
if(DYNSTAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- dependencies
find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA     REQUIRED IMPORTED_TARGET lua5.4)
pkg_check_modules(IPOPT   REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(NLOPT   REQUIRED IMPORTED_TARGET nlopt)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)
pkg_check_modules(CJSON   REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(CMARK   REQUIRED IMPORTED_TARGET libcmark)
find_package(Threads REQUIRED)

# Small dependencies that Debian also ships as static archives are linked
# statically: each shared object costs the dynamic loader symbol look-ups at
# every start (docs/startup.md). Lua stays shared so that a user's own C
# modules find its API; NLopt and cJSON have no archive.
option(DYNSTAB_STATIC_DEPS "Link SQLite, cmark, libedit and CVODES statically" ON)
function(dynstab_static_lib var)
  set(paths "")
  foreach(n ${ARGN})
    find_library(DYNSTAB_STATIC_${n} NAMES lib${n}.a)
    if(NOT DYNSTAB_STATIC_${n})
      set(${var} "" PARENT_SCOPE)
      return()
    endif()
    list(APPEND paths ${DYNSTAB_STATIC_${n}})
  endforeach()
  set(${var} ${paths} PARENT_SCOPE)
endfunction()
set(DYNSTAB_SQLITE_LIBS PkgConfig::SQLITE3)
set(DYNSTAB_CMARK_LIBS PkgConfig::CMARK)
set(DYNSTAB_EDIT_LIBS PkgConfig::LIBEDIT)
set(DYNSTAB_CVODES_STATIC "")
if(DYNSTAB_STATIC_DEPS)
  dynstab_static_lib(a sqlite3)
  if(a)
    set(DYNSTAB_SQLITE_LIBS ${a} ${CMAKE_DL_LIBS} Threads::Threads)
  endif()
  dynstab_static_lib(a cmark)
  if(a)
    set(DYNSTAB_CMARK_LIBS ${a})
  endif()
  dynstab_static_lib(a edit tinfo bsd md)
  if(a)
    set(DYNSTAB_EDIT_LIBS ${a})
  endif()
  dynstab_static_lib(DYNSTAB_CVODES_STATIC sundials_cvodes sundials_nvecserial)
endif()

# SUNDIALS 6.4 ships CMake config files under /usr/lib/<triplet>/cmake/sundials
find_package(SUNDIALS 6.4 CONFIG QUIET)
if(DYNSTAB_CVODES_STATIC)
  set(DYNSTAB_SUNDIALS_LIBS ${DYNSTAB_CVODES_STATIC})
elseif(SUNDIALS_FOUND)
  set(DYNSTAB_SUNDIALS_LIBS SUNDIALS::cvodes SUNDIALS::nvecserial)
else()
  find_library(CVODES_LIB sundials_cvodes REQUIRED)
  find_library(NVECS_LIB sundials_nvecserial REQUIRED)
  set(DYNSTAB_SUNDIALS_LIBS ${CVODES_LIB} ${NVECS_LIB})
endif()

find_library(LAPACKE_LIB lapacke REQUIRED)
find_library(OPENBLAS_LIB openblas REQUIRED)
find_path(RANDOM123_INCLUDE Random123/philox.h REQUIRED)
# kissfft (BSD-3) built in double precision from its source, which
# tools/setup-deps.sh takes from Debian's source package (the binary package
# is single precision only). See docs/dependencies.md.
set(KISSFFT_DIR ${CMAKE_SOURCE_DIR}/third_party/kissfft CACHE PATH "kissfft source folder")
if(NOT EXISTS ${KISSFFT_DIR}/kiss_fftr.c)
  message(FATAL_ERROR "kissfft source not found in ${KISSFFT_DIR}: run tools/setup-deps.sh")
endif()
add_library(kissfft_double STATIC ${KISSFFT_DIR}/kiss_fft.c ${KISSFFT_DIR}/kiss_fftr.c)
target_compile_definitions(kissfft_double PUBLIC kiss_fft_scalar=double)
target_include_directories(kissfft_double SYSTEM PUBLIC ${KISSFFT_DIR})
target_compile_options(kissfft_double PRIVATE -w)
set_target_properties(kissfft_double PROPERTIES POSITION_INDEPENDENT_CODE ON)
find_library(MATH_LIB m REQUIRED)
# UDUNITS-2 (UCAR licence, BSD-like) converts the units of measured files to
# SI (facilities/core/units_si.h). Debian's libudunits2-dev ships no
# udunits2.pc, hence find_path/find_library; statically linked with its
# expat when the archives are there, as the other small libraries.
find_path(UDUNITS2_INCLUDE udunits2.h PATH_SUFFIXES udunits2)
find_library(UDUNITS2_LIB udunits2)
if(NOT UDUNITS2_INCLUDE OR NOT UDUNITS2_LIB)
  message(FATAL_ERROR "UDUNITS-2 not found: run tools/setup-deps.sh (Debian package libudunits2-dev)")
endif()
set(DYNSTAB_UDUNITS_LIBS ${UDUNITS2_LIB})
if(DYNSTAB_STATIC_DEPS)
  dynstab_static_lib(a udunits2 expat)
  if(a)
    set(DYNSTAB_UDUNITS_LIBS ${a})
  endif()
endif()

set(DYNSTAB_HAVE_MPI 0)
if(DYNSTAB_MPI)
  set(MPI_C_FIND_QUIETLY ON)
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    set(DYNSTAB_HAVE_MPI 1)
  endif()
endif()

# Git revision for reproducibility stamps.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE DYNSTAB_GIT_REV
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DYNSTAB_GIT_REV)
  set(DYNSTAB_GIT_REV "unknown")
endif()
configure_file(cmake/dynstab_config.h.in ${CMAKE_BINARY_DIR}/generated/dynstab_config.h @ONLY)

# ------------------------------------------------------------------ libraries
# facilities/ and sid/ are split into one subfolder per area (core,
# instruments, one per facility; smoothing, regression, ...): every subfolder
# is an include directory, so a file includes "name.h" wherever it lives.
function(dynstab_subdirs var top)
  file(GLOB children LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/${top}/*)
  set(dirs "")
  foreach(c ${children})
    if(IS_DIRECTORY ${c})
      list(APPEND dirs ${c})
    endif()
  endforeach()
  list(SORT dirs)
  set(${var} ${dirs} PARENT_SCOPE)
endfunction()
file(GLOB_RECURSE FACILITIES_SRC CONFIGURE_DEPENDS facilities/*.c)
dynstab_subdirs(FACILITIES_DIRS facilities)
add_library(facilities STATIC ${FACILITIES_SRC})
# DOP853's loops over the components of small systems (the output-error
# engine's states and sensitivities, 16-300 values): vectorised, they take
# half the instructions; the component loops are independent, so the
# results are bit-identical (no reassociation without -ffast-math). The
# equations of motion (rigid_body.c, quaternion.c, aero.c, air.c) and the
# free flight's channel loops (free_flight.c), at every rhs evaluation and
# output sample, likewise: -O3 for all six (its vectoriser cost model and
# loop transformations; -O3 changes no floating-point semantics, so the
# same bits; a free flight with every channel read takes 6 % fewer
# instructions than at -O2: docs/methods.md, "As a script sees it").
set_source_files_properties(facilities/core/dop853.c facilities/core/rigid_body.c facilities/core/quaternion.c
  facilities/core/aero.c facilities/core/air.c facilities/core/free_flight.c PROPERTIES COMPILE_OPTIONS
  "$<$<NOT:$<CONFIG:Debug>>:-O3>")
target_include_directories(facilities PUBLIC ${FACILITIES_DIRS} ${CMAKE_BINARY_DIR}/generated ${RANDOM123_INCLUDE})
target_include_directories(facilities SYSTEM PRIVATE ${UDUNITS2_INCLUDE})
# LAPACKE (with OpenBLAS) is opened on first use, not linked
# (facilities/core/lazy_library.h): only dlopen is linked here.
target_link_libraries(facilities PUBLIC ${DYNSTAB_SUNDIALS_LIBS} ${DYNSTAB_UDUNITS_LIBS} ${MATH_LIB} Threads::Threads
                      ${CMAKE_DL_LIBS})

file(GLOB_RECURSE SID_SRC CONFIGURE_DEPENDS sid/*.c)
dynstab_subdirs(SID_DIRS sid)
add_library(sid STATIC ${SID_SRC})
target_include_directories(sid PUBLIC ${SID_DIRS})
# Ipopt is opened on first use, not linked, like LAPACKE (the loader is
# facilities/core/lazy_library.h; Ipopt's forwarders are sid/core/lazy_ipopt.c).
# Only its headers are needed here.
target_include_directories(sid SYSTEM PUBLIC ${IPOPT_INCLUDE_DIRS})
target_compile_options(sid PUBLIC ${IPOPT_CFLAGS_OTHER})
target_link_libraries(sid PUBLIC facilities PkgConfig::NLOPT kissfft_double ${CMAKE_DL_LIBS})

# stdlib: C bindings l_<name>.c each export dsl_open_<name>(lua_State*); the
# Lua-side files stdlib/lua/*.lua are compiled into the binary as strings.
file(GLOB STDLIB_SRC CONFIGURE_DEPENDS stdlib/*.c)
file(GLOB STDLIB_LUA CONFIGURE_DEPENDS stdlib/lua/*.lua)
file(GLOB DOCS_REF CONFIGURE_DEPENDS docs/reference/*.md)
list(SORT STDLIB_LUA)
list(SORT DOCS_REF)
# The Lua stdlib is embedded as bytecode compiled by the same liblua
# (cmake/lua_precompile.c): start-up then loads it without parsing.
add_executable(lua_precompile cmake/lua_precompile.c)
target_link_libraries(lua_precompile PRIVATE PkgConfig::LUA)
set(STDLIB_LUAC "")
foreach(f ${STDLIB_LUA})
  get_filename_component(n ${f} NAME_WE)
  set(bc ${CMAKE_BINARY_DIR}/generated/lua/${n}.luac)
  add_custom_command(OUTPUT ${bc}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/generated/lua
    COMMAND lua_precompile ${f} "=[dynstab] ${n}" ${bc}
    DEPENDS ${f} lua_precompile
    COMMENT "Compiling stdlib/lua/${n}.lua to bytecode")
  list(APPEND STDLIB_LUAC ${bc})
endforeach()
set(EMBED_C ${CMAKE_BINARY_DIR}/generated/stdlib_embedded.c)
add_custom_command(OUTPUT ${EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_C} -DSTDLIB_SRC="${STDLIB_SRC}"
          -DSTDLIB_LUA="${STDLIB_LUAC}" -DDOCS_REF="${DOCS_REF}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${STDLIB_LUAC} ${DOCS_REF} ${STDLIB_SRC} ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the Lua stdlib and reference docs")
add_library(stdlib STATIC ${STDLIB_SRC} ${EMBED_C})
target_include_directories(stdlib PUBLIC stdlib)
target_link_libraries(stdlib PUBLIC sid PkgConfig::LUA ${DYNSTAB_SQLITE_LIBS} PkgConfig::CJSON ${DYNSTAB_CMARK_LIBS})
target_link_libraries(stdlib PUBLIC ${CMAKE_DL_LIBS})
# Open MPI is a loadable module opened only under mpirun (stdlib/mpi_transport.h).
if(DYNSTAB_HAVE_MPI)
  add_library(dynstab_mpi MODULE stdlib/mpi/mpi_transport_plugin.c)
  set_target_properties(dynstab_mpi PROPERTIES PREFIX "" OUTPUT_NAME dynstab_mpi
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_include_directories(dynstab_mpi PRIVATE stdlib ${FACILITIES_DIRS})
  target_link_libraries(dynstab_mpi PRIVATE MPI::MPI_C)
endif()

file(GLOB INTERP_SRC CONFIGURE_DEPENDS interp/*.c)
add_executable(dynstab ${INTERP_SRC})
target_link_libraries(dynstab PRIVATE stdlib ${DYNSTAB_EDIT_LIBS})
if(DYNSTAB_HAVE_MPI)
  add_dependencies(dynstab dynstab_mpi)
endif()

# ---------------------------------------------------------------------- tests
enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
