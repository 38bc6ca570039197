-- LuaRocks spec: `luarocks --lua-version 5.4 make rockspec/rivals-scm-1.rockspec`
-- from the repository's root builds the C core and the module with CMake.
rockspec_format = "3.0"
package = "rivals"
version = "scm-1"
source = {
   url = "git+file://./",
}
description = {
   summary = "Learn how characters compete (zero-sum Markov games) and animate them",
   detailed = [[
rivals trains globally optimal mixed strategies for two-player zero-sum Markov
games (minimax value iteration, one exact matrix game per state) on the pose
grid of two competing characters, and synthesizes animation from captured
locomotion clips: chases, distance keeping, gunfights, teams against teams.]],
   license = "MIT",
}
dependencies = {
   "lua >= 5.4, < 5.5",
}
external_dependencies = {
   GLPK = { header = "glpk.h", library = "glpk" },
   ZLIB = { header = "zlib.h", library = "z" },
}
build = {
   type = "cmake",
   -- LuaRocks passes no paths to CMake by itself: give it every one.
   variables = {
      CMAKE_BUILD_TYPE = "Release",
      CMAKE_INSTALL_PREFIX = "$(PREFIX)",
      LUA_INCDIR = "$(LUA_INCDIR)",
      LUA_LIBDIR = "$(LIBDIR)",
      LUA_LUADIR = "$(LUADIR)",
      GLPK_DIR = "$(GLPK_DIR)",
      ZLIB_ROOT = "$(ZLIB_DIR)",
      RIVALS_TESTS = "OFF",
      RIVALS_BENCH = "OFF",
   },
}
