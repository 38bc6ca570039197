/*
 * rvl.h - what the Lua binding's files share.  The binding is thin: it
 * checks arguments, calls the core and turns core errors into Lua errors
 * (misuse) or nil, message (files).  Each lua_*.c file registers its
 * functions into the module table with rvl_open_*.
 */
#ifndef RVL_H
#define RVL_H

#include "rivals.h"

#include <lauxlib.h>
#include <lua.h>

/* Raises a Lua error with a printf-formatted message (any conversion, unlike
 * luaL_error) and no position prefix: messages say where themselves. */
int rvl_errorf(lua_State *L, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Raises a Lua error "<where>: <class>: <message>" from a core error. */
int rvl_raise(lua_State *L, const char *where, const rv_error *err);
/* Pushes nil, "<message>", "<class>" and returns 3. */
int rvl_fail(lua_State *L, const rv_error *err);

/* Optional fields of an options table at index idx (absent or nil: dflt);
 * a wrong type raises "<where>: field '<key>' must be ...". */
double rvl_opt_number(lua_State *L, int idx, const char *key, double dflt, const char *where);
lua_Integer rvl_opt_integer(lua_State *L, int idx, const char *key, lua_Integer dflt,
                            const char *where);
int rvl_opt_boolean(lua_State *L, int idx, const char *key, int dflt, const char *where);
const char *rvl_opt_string(lua_State *L, int idx, const char *key, const char *dflt,
                           const char *where);

/* A Lua reward function as a core rv_reward_fn: calls fn(s, s2, A[a], B[b])
 * with s, s2 = {x=, y=, theta=} (s2 is reused between calls) and A, B the
 * action tables.  fn, acta, actb are stack indices; init pushes 2 tables. */
typedef struct rvl_reward {
    lua_State *L;
    int fn, acta, actb, s, s2;
    rv_pose last;
    int have_s;
} rvl_reward;

void rvl_reward_init(rvl_reward *c, lua_State *L, int fn, int acta, int actb);
int rvl_reward_call(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                    rv_error *err);
/* The model userdata at idx; raises if it is not one. */
rv_model *rvl_check_model(lua_State *L, int idx);
/* If the model at idx carries a Lua reward, pushes it, its action tables and
 * the two state tables (5 values), fills c and returns 1; else returns 0. */
int rvl_model_reward(lua_State *L, int idx, rvl_reward *c);

/* Makes a userdata class: a metatable `name` with __gc and __close (both
 * gc), __name, and __index = the methods plus close.  The method table is
 * also stored as classes[name] in the module table (at index -1 on entry),
 * so that lua/rivals can add methods written in Lua. */
void rvl_new_class(lua_State *L, const char *name, const luaL_Reg *methods, lua_CFunction gc);

/* Registration of each part's functions into the table at the top. */
void rvl_open_solver(lua_State *L);
void rvl_open_model(lua_State *L);
void rvl_open_clip(lua_State *L);
void rvl_open_scene(lua_State *L);

#endif
