/*
 * lua_scene.c - the Lua binding of the scene part (registered by rvl_open_scene).
 */
#include "rvl.h"

void rvl_open_scene(lua_State *L)
{
    (void)L;
}
