/*
 * lua_solver.c - the Lua binding of the matrix-game solvers (registered by
 * rvl_open_solver):
 *
 *     v, pA, pB = rivals.solve_matrix(R [, { solver = "fast" | "glpk" }])
 *     ex, ey    = rivals.exploitability(R, pA, pB, v)
 *
 * R is a table of rows, R[a][b] the payoff to the row player (maximizer).
 * Every argument is checked before anything reaches the core, and messages
 * use 1-based Lua indices.  The matrix lives in a userdata, so a raised
 * error never leaks; the core's solver is created and freed between Lua
 * calls that cannot raise.
 */
#include "rvl.h"

#include <math.h>
#include <string.h>

/* The largest game the binding accepts per side (rivals.h allows more). */
#define RVL_MG_MAX 1024

static const char *number_text(lua_State *L, int idx)
{
    if (lua_type(L, idx) != LUA_TNUMBER) return lua_typename(L, lua_type(L, idx));
    double a = lua_tonumber(L, idx);
    return isnan(a) ? "nan" : (a > 0 ? "inf" : "-inf");
}

/* Reads the matrix at idx into a new userdata (pushed) of n*m doubles;
 * raises on anything malformed. */
static double *read_matrix(lua_State *L, int idx, const char *where, int *pn, int *pm)
{
    if (lua_type(L, idx) != LUA_TTABLE)
        luaL_error(L, "%s: R must be a non-empty table of rows (got %s)", where,
                   luaL_typename(L, idx));
    lua_Unsigned n = lua_rawlen(L, idx);
    if (n == 0)
        luaL_error(L, "%s: R must be a non-empty table of rows (got an empty table)", where);
    if (lua_rawgeti(L, idx, 1) != LUA_TTABLE)
        luaL_error(L, "%s: R[1] must be a table of numbers (got %s)", where, luaL_typename(L, -1));
    lua_Unsigned m = lua_rawlen(L, -1);
    lua_pop(L, 1);
    if (m == 0) luaL_error(L, "%s: row 1 is empty", where);
    if (n > RVL_MG_MAX || m > RVL_MG_MAX)
        luaL_error(L, "%s: a game of %I x %I is too large (at most %d x %d)", where, (lua_Integer)n,
                   (lua_Integer)m, RVL_MG_MAX, RVL_MG_MAX);
    size_t count = (size_t)n * (size_t)m;
    double *R = lua_newuserdatauv(L, count * sizeof(double), 0);
    for (lua_Unsigned i = 1; i <= n; i++) {
        if (lua_rawgeti(L, idx, (lua_Integer)i) != LUA_TTABLE)
            luaL_error(L, "%s: R[%I] must be a table of numbers (got %s)", where, (lua_Integer)i,
                       luaL_typename(L, -1));
        lua_Unsigned len = lua_rawlen(L, -1);
        if (len != m)
            luaL_error(L, "%s: row %I has %I %s, row 1 has %I", where, (lua_Integer)i,
                       (lua_Integer)len, len == 1 ? "entry" : "entries", (lua_Integer)m);
        for (lua_Unsigned j = 1; j <= m; j++) {
            int t = lua_rawgeti(L, -1, (lua_Integer)j);
            double a = t == LUA_TNUMBER ? lua_tonumber(L, -1) : NAN;
            if (t != LUA_TNUMBER || !isfinite(a))
                luaL_error(L, "%s: R[%I][%I] must be a finite number (got %s)", where,
                           (lua_Integer)i, (lua_Integer)j, number_text(L, -1));
            R[(i - 1) * m + (j - 1)] = a;
            lua_pop(L, 1);
        }
        lua_pop(L, 1);
    }
    *pn = (int)n;
    *pm = (int)m;
    return R;
}

/* Reads a probability vector of exactly len finite numbers into p. */
static void read_vector(lua_State *L, int idx, const char *where, const char *name, int len,
                        double *p)
{
    if (lua_type(L, idx) != LUA_TTABLE)
        luaL_error(L, "%s: %s must be a table of %d numbers (got %s)", where, name, len,
                   luaL_typename(L, idx));
    lua_Unsigned got = lua_rawlen(L, idx);
    if (got != (lua_Unsigned)len)
        luaL_error(L, "%s: %s has %I %s, R needs %d", where, name, (lua_Integer)got,
                   got == 1 ? "entry" : "entries", len);
    for (int k = 1; k <= len; k++) {
        int t = lua_rawgeti(L, idx, k);
        double a = t == LUA_TNUMBER ? lua_tonumber(L, -1) : NAN;
        if (t != LUA_TNUMBER || !isfinite(a))
            luaL_error(L, "%s: %s[%d] must be a finite number (got %s)", where, name, k,
                       number_text(L, -1));
        p[k - 1] = a;
        lua_pop(L, 1);
    }
}

static void push_vector(lua_State *L, const double *p, int len)
{
    lua_createtable(L, len, 0);
    for (int k = 0; k < len; k++) {
        lua_pushnumber(L, p[k]);
        lua_rawseti(L, -2, k + 1);
    }
}

static rv_solver check_solver(lua_State *L, int idx, const char *where)
{
    if (lua_isnoneornil(L, idx)) return RV_SOLVER_FAST;
    if (lua_type(L, idx) != LUA_TTABLE)
        luaL_error(L, "%s: options must be a table (got %s)", where, luaL_typename(L, idx));
    const char *name = rvl_opt_string(L, idx, "solver", "fast", where);
    if (strcmp(name, "fast") == 0) return RV_SOLVER_FAST;
    if (strcmp(name, "glpk") == 0) return RV_SOLVER_GLPK;
    luaL_error(L, "%s: field 'solver' must be \"fast\" or \"glpk\" (got \"%s\")", where, name);
    return RV_SOLVER_FAST;
}

static int l_solve_matrix(lua_State *L)
{
    const char *where = "rivals.solve_matrix";
    int n, m;
    lua_settop(L, 2); /* what this pushes must not pose as arguments */
    double *R = read_matrix(L, 1, where, &n, &m);
    rv_solver kind = check_solver(L, 2, where);
    double *xy = lua_newuserdatauv(L, ((size_t)n + (size_t)m) * sizeof(double), 0);
    double v = 0;
    rv_error err = {RV_OK, ""};
    if (rv_solve_matrix(kind, R, n, m, &v, xy, xy + n, &err) != RV_OK)
        return rvl_raise(L, where, &err);
    lua_pushnumber(L, v);
    push_vector(L, xy, n);
    push_vector(L, xy + n, m);
    return 3;
}

static int l_exploitability(lua_State *L)
{
    const char *where = "rivals.exploitability";
    int n, m;
    lua_settop(L, 4);
    double *R = read_matrix(L, 1, where, &n, &m);
    double *xy = lua_newuserdatauv(L, ((size_t)n + (size_t)m) * sizeof(double), 0);
    read_vector(L, 2, where, "pA", n, xy);
    read_vector(L, 3, where, "pB", m, xy + n);
    double v = luaL_checknumber(L, 4), ex, ey;
    if (!isfinite(v))
        luaL_error(L, "%s: v must be a finite number (got %s)", where, number_text(L, 4));
    rv_mg_exploitability(R, n, m, xy, xy + n, v, &ex, &ey);
    lua_pushnumber(L, ex);
    lua_pushnumber(L, ey);
    return 2;
}

void rvl_open_solver(lua_State *L)
{
    static const luaL_Reg fns[] = {
        {"solve_matrix", l_solve_matrix}, {"exploitability", l_exploitability}, {NULL, NULL}};
    luaL_setfuncs(L, fns, 0);
}
