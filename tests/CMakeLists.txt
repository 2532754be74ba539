# Tests: C unit tests (tests/c/test_*.c, one executable each), Lua script
# tests (tests/lua/test_*.lua, run by dynstab), every example script
# (scripts/*.lua) and shell-driven tests (tests/sh/test_*.sh).
# Reference data the tests read: copied into the repository (tests/reference/
# README.md gives sources and terms), so a clone needs nothing beside it.
# (A plain variable, not a cache entry: a build directory configured before
# the copy would otherwise keep pointing at the old shared folder.)
set(DYNSTAB_REFERENCE_DIR ${CMAKE_SOURCE_DIR}/tests/reference)
# A test skipped for a missing tool exits 77 and is reported as skipped,
# never as passed.
set(TEST_ENV "DYNSTAB_REFERENCE_DIR=${DYNSTAB_REFERENCE_DIR};DYNSTAB_SOURCE_DIR=${CMAKE_SOURCE_DIR};DYNSTAB_BINARY_DIR=${CMAKE_BINARY_DIR};DYNSTAB=$<TARGET_FILE:dynstab>;HOME=${CMAKE_BINARY_DIR}/test-home;ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/fuzz/lsan.supp:print_suppressions=0")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-home)

file(GLOB C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/c/test_*.c)
foreach(src ${C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/c/unit.c)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/c)
  target_link_libraries(${name} PRIVATE stdlib)
  target_compile_definitions(${name} PRIVATE DYNSTAB_REFERENCE_DIR="${DYNSTAB_REFERENCE_DIR}")
  add_test(NAME c_${name} COMMAND ${name})
  set_tests_properties(c_${name} PROPERTIES ENVIRONMENT "${TEST_ENV}" LABELS "c" SKIP_RETURN_CODE 77)
endforeach()

file(GLOB LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(src ${LUA_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(wd ${CMAKE_BINARY_DIR}/test-work/${name})
  file(MAKE_DIRECTORY ${wd})
  add_test(NAME lua_${name} COMMAND dynstab ${src} WORKING_DIRECTORY ${wd})
  set_tests_properties(lua_${name} PROPERTIES ENVIRONMENT "${TEST_ENV}" LABELS "lua" SKIP_RETURN_CODE 77)
endforeach()

file(GLOB SCRIPTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scripts/*.lua)
foreach(src ${SCRIPTS})
  get_filename_component(name ${src} NAME_WE)
  set(wd ${CMAKE_BINARY_DIR}/test-work/script_${name})
  file(MAKE_DIRECTORY ${wd})
  add_test(NAME script_${name} COMMAND dynstab ${src} WORKING_DIRECTORY ${wd})
  set_tests_properties(script_${name} PROPERTIES ENVIRONMENT "${TEST_ENV};DYNSTAB_TEST=1" LABELS "script" SKIP_RETURN_CODE 77)
endforeach()

file(GLOB SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sh/test_*.sh)
foreach(src ${SH_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(wd ${CMAKE_BINARY_DIR}/test-work/sh_${name})
  file(MAKE_DIRECTORY ${wd})
  add_test(NAME sh_${name} COMMAND bash ${src} WORKING_DIRECTORY ${wd})
  set_tests_properties(sh_${name} PROPERTIES ENVIRONMENT "${TEST_ENV}" LABELS "sh" SKIP_RETURN_CODE 77)
endforeach()
# The Chromium report test also checks the flagship study's quick report,
# which the script_flagship test writes: run that first.
if(TEST script_flagship AND TEST sh_test_report_chromium)
  set_tests_properties(script_flagship PROPERTIES FIXTURES_SETUP flagship_report)
  set_tests_properties(sh_test_report_chromium PROPERTIES FIXTURES_REQUIRED flagship_report)
endif()
# The fuzz runs need clang's libFuzzer; without it the scripts exit 77.
foreach(fuzz sh_test_fuzz_readers sh_test_fuzz_store)
  if(TEST ${fuzz})
    set_tests_properties(${fuzz} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
endforeach()
