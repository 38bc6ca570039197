/*
 * lua_clip.c - the Lua binding of the clip part (registered by rvl_open_clip).
 */
#include "rvl.h"

void rvl_open_clip(lua_State *L)
{
    (void)L;
}
