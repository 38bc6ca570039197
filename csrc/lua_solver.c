/*
 * lua_solver.c - the Lua binding of the solver part (registered by rvl_open_solver).
 */
#include "rvl.h"

void rvl_open_solver(lua_State *L)
{
    (void)L;
}
