# rivals: the C core (a library usable without Lua), the Lua 5.4 module on top
# of it, the C unit tests and the busted specs (run through ctest).
cmake_minimum_required(VERSION 3.18)
project(rivals VERSION 0.1.0 LANGUAGES C)

option(RIVALS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RIVALS_TESTS "Build the C unit tests and register the busted specs" ON)
option(RIVALS_LUA_MODULE "Build the Lua 5.4 module" ON)
option(RIVALS_BENCH "Build the benchmarks in bench/" ON)
set(RIVALS_MOCAP "" CACHE PATH "Folder of captured BVH clips for the tests (RIVALS_MOCAP)")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")

add_compile_options(-Wall -Wextra -Werror)
if(RIVALS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies: GLPK (no CMake package ships with it), zlib, threads, Lua headers
find_path(GLPK_INCLUDE_DIR glpk.h HINTS ${GLPK_DIR}/include)
find_library(GLPK_LIBRARY NAMES glpk HINTS ${GLPK_DIR}/lib)
if(NOT GLPK_INCLUDE_DIR OR NOT GLPK_LIBRARY)
  message(FATAL_ERROR "GLPK not found: install libglpk-dev (or set GLPK_DIR)")
endif()
find_package(ZLIB REQUIRED)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)

# --- the core library
file(GLOB RIVALS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/csrc/*.c)
list(FILTER RIVALS_CORE_SOURCES EXCLUDE REGEX "/lua_[^/]*\\.c$")
add_library(rivals_core STATIC ${RIVALS_CORE_SOURCES})
target_include_directories(rivals_core PUBLIC ${CMAKE_SOURCE_DIR}/csrc)
target_include_directories(rivals_core PRIVATE ${GLPK_INCLUDE_DIR})
target_compile_definitions(rivals_core PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(rivals_core PUBLIC ${GLPK_LIBRARY} ZLIB::ZLIB Threads::Threads m)

# --- the Lua module: rivals.core (lib/lua/5.4/rivals/core.so) + lua/rivals/*.lua
if(RIVALS_LUA_MODULE)
  find_path(LUA_INCDIR lua.h
            HINTS ${LUA_INCDIR} PATH_SUFFIXES lua5.4 lua/5.4 lua54
            PATHS /usr/include /usr/local/include NO_CACHE)
  if(NOT LUA_INCDIR OR NOT EXISTS ${LUA_INCDIR}/lua.h)
    message(FATAL_ERROR "Lua 5.4 headers not found: install liblua5.4-dev (or set LUA_INCDIR)")
  endif()
  file(STRINGS ${LUA_INCDIR}/lua.h _lua_ver REGEX "^#define LUA_VERSION_MINOR")
  if(NOT _lua_ver MATCHES "\"4\"")
    message(FATAL_ERROR "${LUA_INCDIR}/lua.h is not Lua 5.4")
  endif()
  file(GLOB RIVALS_LUA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/csrc/lua_*.c)
  add_library(rivals_lua MODULE ${RIVALS_LUA_SOURCES})
  target_include_directories(rivals_lua PRIVATE ${LUA_INCDIR})
  target_compile_definitions(rivals_lua PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(rivals_lua PRIVATE rivals_core)
  # Lua modules take the interpreter's symbols at load time; do not link liblua.
  set_target_properties(rivals_lua PROPERTIES PREFIX "" OUTPUT_NAME core
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/rivals)

  if(NOT LUA_LIBDIR)
    set(LUA_LIBDIR ${CMAKE_INSTALL_PREFIX}/lib/lua/5.4)
  endif()
  if(NOT LUA_LUADIR)
    set(LUA_LUADIR ${CMAKE_INSTALL_PREFIX}/share/lua/5.4)
  endif()
  install(TARGETS rivals_lua LIBRARY DESTINATION ${LUA_LIBDIR}/rivals)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/lua/rivals DESTINATION ${LUA_LUADIR}
          FILES_MATCHING PATTERN "*.lua")
endif()

# --- tests: C unit tests and busted specs, all through ctest
if(RIVALS_TESTS)
  enable_testing()
  if(RIVALS_MOCAP STREQUAL "")
    if(DEFINED ENV{RIVALS_MOCAP})
      set(RIVALS_MOCAP $ENV{RIVALS_MOCAP})
    elseif(EXISTS ${CMAKE_SOURCE_DIR}/../shared/mocap)
      get_filename_component(RIVALS_MOCAP ${CMAKE_SOURCE_DIR}/../shared/mocap ABSOLUTE)
    endif()
  endif()
  set(_test_env "RIVALS_MOCAP=${RIVALS_MOCAP}" "RIVALS_ROOT=${CMAKE_SOURCE_DIR}")

  file(GLOB RIVALS_C_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/c/test_*.c)
  foreach(src ${RIVALS_C_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/c ${GLPK_INCLUDE_DIR})
    target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L)
    target_link_libraries(${name} PRIVATE rivals_core)
    add_test(NAME c.${name} COMMAND ${name})
    set_tests_properties(c.${name} PROPERTIES ENVIRONMENT "${_test_env}"
                         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endforeach()

  if(RIVALS_LUA_MODULE)
    find_program(LUA54 NAMES lua5.4 lua54)
    find_program(BUSTED busted)
    if(NOT LUA54 OR NOT BUSTED)
      message(FATAL_ERROR "lua5.4 and busted are needed for the specs: install lua5.4 lua-busted")
    endif()
    set(_lua_env
        "LUA_PATH=${CMAKE_SOURCE_DIR}/lua/?.lua\;${CMAKE_SOURCE_DIR}/lua/?/init.lua\;${CMAKE_SOURCE_DIR}/tests/spec/?.lua\;\;"
        "LUA_CPATH=${CMAKE_BINARY_DIR}/?.so\;\;")
    if(RIVALS_SANITIZE)
      # lua5.4 itself is not instrumented: preload the runtime for the module.
      execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                      OUTPUT_VARIABLE _asan OUTPUT_STRIP_TRAILING_WHITESPACE)
      list(APPEND _lua_env "LD_PRELOAD=${_asan}" "ASAN_OPTIONS=detect_leaks=1")
    endif()
    # the LuaRocks build gives a tree where require("rivals") works
    find_program(LUAROCKS luarocks)
    if(LUAROCKS AND NOT RIVALS_SANITIZE)
      add_test(NAME rockspec COMMAND ${CMAKE_SOURCE_DIR}/tests/rockspec_test.sh ${LUAROCKS} ${LUA54})
      set_tests_properties(rockspec PROPERTIES WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    endif()
    file(GLOB RIVALS_SPECS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/spec/*_spec.lua)
    foreach(spec ${RIVALS_SPECS})
      get_filename_component(name ${spec} NAME_WE)
      add_test(NAME lua.${name} COMMAND ${LUA54} ${BUSTED} -o utfTerminal ${spec})
      set_tests_properties(lua.${name} PROPERTIES
                           ENVIRONMENT "${_test_env};${_lua_env}"
                           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    endforeach()
  endif()
endif()

# --- benchmarks (bench/bench_*.c): built, not run by the tests
if(RIVALS_BENCH)
file(GLOB RIVALS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.c)
  foreach(src ${RIVALS_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/csrc ${GLPK_INCLUDE_DIR})
    target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L)
    target_link_libraries(${name} PRIVATE rivals_core)
  endforeach()
endif()
