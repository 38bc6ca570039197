/*
 * lua_rivals.c - luaopen_rivals_core and the binding's shared helpers.  The
 * C module is rivals.core; lua/rivals/init.lua builds the public API on it.
 */
#include "rvl.h"
#include "rv_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int rvl_errorf(lua_State *L, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    lua_pushstring(L, buf);
    return lua_error(L);
}

int rvl_raise(lua_State *L, const char *where, const rv_error *err)
{
    return rvl_errorf(L, "%s: %s: %s", where, rv_code_name(err->code), err->msg);
}

int rvl_fail(lua_State *L, const rv_error *err)
{
    lua_pushnil(L);
    lua_pushstring(L, err->msg);
    lua_pushstring(L, rv_code_name(err->code));
    return 3;
}

static int field(lua_State *L, int idx, const char *key)
{
    return lua_getfield(L, idx, key);
}

double rvl_opt_number(lua_State *L, int idx, const char *key, double dflt, const char *where)
{
    double v = dflt;
    int t = field(L, idx, key);
    if (t == LUA_TNUMBER)
        v = lua_tonumber(L, -1);
    else if (t != LUA_TNIL)
        rvl_errorf(L, "%s: field '%s' must be a number (got %s)", where, key, lua_typename(L, t));
    lua_pop(L, 1);
    return v;
}

lua_Integer rvl_opt_integer(lua_State *L, int idx, const char *key, lua_Integer dflt,
                            const char *where)
{
    lua_Integer v = dflt;
    int t = field(L, idx, key), ok = 0;
    if (t == LUA_TNIL)
        ok = 1;
    else if (t == LUA_TNUMBER) {
        v = lua_tointegerx(L, -1, &ok);
    }
    if (!ok)
        rvl_errorf(L, "%s: field '%s' must be an integer (got %s)", where, key,
                   t == LUA_TNUMBER ? lua_tostring(L, -1) : lua_typename(L, t));
    lua_pop(L, 1);
    return v;
}

int rvl_opt_boolean(lua_State *L, int idx, const char *key, int dflt, const char *where)
{
    int v = dflt, t = field(L, idx, key);
    if (t == LUA_TBOOLEAN)
        v = lua_toboolean(L, -1);
    else if (t != LUA_TNIL)
        rvl_errorf(L, "%s: field '%s' must be a boolean (got %s)", where, key, lua_typename(L, t));
    lua_pop(L, 1);
    return v;
}

const char *rvl_opt_string(lua_State *L, int idx, const char *key, const char *dflt,
                           const char *where)
{
    const char *v = dflt;
    int t = field(L, idx, key);
    if (t == LUA_TSTRING)
        v = lua_tostring(L, -1); /* stays alive: the table holds it */
    else if (t != LUA_TNIL)
        rvl_errorf(L, "%s: field '%s' must be a string (got %s)", where, key, lua_typename(L, t));
    lua_pop(L, 1);
    return v;
}

/* core.write_file(path, text) -> true | nil, message: an atomic write
 * (rv_atomic_begin / rv_atomic_end), for the Lua side's JSON and SVG. */
static int l_write_file(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    size_t len;
    const char *text = luaL_checklstring(L, 2, &len);
    rv_error err;
    char *tmp;
    FILE *f = rv_atomic_begin(path, &tmp, &err);
    if (!f) return rvl_fail(L, &err);
    int ok = fwrite(text, 1, len, f) == len;
    if (rv_atomic_end(f, tmp, path, ok, &err)) return rvl_fail(L, &err);
    lua_pushboolean(L, 1);
    return 1;
}

/* See rvl.h.  Stack on entry: ..., module. */
void rvl_new_class(lua_State *L, const char *name, const luaL_Reg *methods, lua_CFunction gc)
{
    luaL_newmetatable(L, name);
    lua_pushcfunction(L, gc);
    lua_setfield(L, -2, "__gc");
    lua_pushcfunction(L, gc);
    lua_setfield(L, -2, "__close");
    lua_newtable(L);
    luaL_setfuncs(L, methods, 0);
    lua_pushcfunction(L, gc);
    lua_setfield(L, -2, "close");
    lua_getfield(L, -3, "classes");
    lua_pushvalue(L, -2);
    lua_setfield(L, -2, name);
    lua_pop(L, 1);
    lua_setfield(L, -2, "__index");
    lua_pushstring(L, name);
    lua_setfield(L, -2, "__name");
    lua_pop(L, 1);
}

int luaopen_rivals_core(lua_State *L)
{
    lua_newtable(L);
    lua_newtable(L);
    lua_setfield(L, -2, "classes");
    lua_pushcfunction(L, l_write_file);
    lua_setfield(L, -2, "write_file");
    lua_pushliteral(L, RV_VERSION);
    lua_setfield(L, -2, "version");
    rvl_open_solver(L);
    rvl_open_model(L);
    rvl_open_clip(L);
    rvl_open_scene(L);
    return 1;
}
