/*
 * lua_model.c - the binding of pose games, models, model files, general
 * Markov games, the RNG and the pose helpers.  Checks arguments, calls the
 * core, converts errors; the user-facing validation and names live in
 * lua/rivals/init.lua.
 *
 * Userdata own their core objects (__gc and __close); each is given its
 * metatable before the core object is made, so a raised error never leaks.
 * A pose game keeps its Lua reward function and action tables as user values
 * (1: reward, 2: A's actions, 3: B's actions); models trained from it get
 * them too, so that runtime strategies evaluate the same reward.
 */
#include "rvl.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define POSEGAME "rivals.posegame"
#define MODEL "rivals.model"
#define MARKOV "rivals.markov"
#define MMODEL "rivals.markovmodel"
#define RNG "rivals.rng"

typedef struct {
    rv_posegame *g;
} posegame_ud;
typedef struct {
    rv_model *m;
} model_ud;
typedef struct {
    rv_markov *g;
} markov_ud;
typedef struct {
    rv_markov_model *m;
} mmodel_ud;

/* ------------------------------------------------------------ helpers */

/* The value at idx for a message: numbers as %.14g ("nan", not "-nan"),
 * other values by type. */
static const char *value_text(lua_State *L, int idx, char *buf, size_t len)
{
    if (lua_type(L, idx) == LUA_TNUMBER) {
        if (lua_isinteger(L, idx))
            snprintf(buf, len, "%lld", (long long)lua_tointeger(L, idx));
        else {
            double v = lua_tonumber(L, idx);
            if (isnan(v))
                snprintf(buf, len, "nan");
            else
                snprintf(buf, len, "%.14g", v);
        }
        return buf;
    }
    return luaL_typename(L, idx);
}

static double field_number(lua_State *L, int idx, const char *key, const char *where)
{
    int isnum;
    lua_getfield(L, idx, key);
    double v = lua_tonumberx(L, -1, &isnum);
    if (!isnum) rvl_errorf(L, "%s: field '%s' must be a number", where, key);
    lua_pop(L, 1);
    return v;
}

static int field_int(lua_State *L, int idx, const char *key, const char *where)
{
    int isnum;
    lua_getfield(L, idx, key);
    lua_Integer v = lua_tointegerx(L, -1, &isnum);
    if (!isnum || v < -2147483647 || v > 2147483647)
        rvl_errorf(L, "%s: field '%s' must be an integer", where, key);
    lua_pop(L, 1);
    return (int)v;
}

static void push_info(lua_State *L, const rv_train_info *i)
{
    lua_createtable(L, 0, 24);
#define SETN(k, v) (lua_pushnumber(L, (v)), lua_setfield(L, -2, k))
#define SETI(k, v) (lua_pushinteger(L, (v)), lua_setfield(L, -2, k))
    SETI("sweeps", i->sweeps);
    SETI("eval_sweeps", i->eval_sweeps);
    SETI("fallbacks", i->fallbacks);
    SETN("residual", i->residual);
    lua_pushboolean(L, i->converged);
    lua_setfield(L, -2, "converged");
    SETN("tolerance", i->tolerance);
    SETN("train_seconds", i->train_seconds);
    SETN("compile_seconds", i->compile_seconds);
    SETN("setup_seconds", i->setup_seconds);
    SETN("lp_seconds", i->lp_seconds);
    SETN("eval_seconds", i->eval_seconds);
    SETN("seconds_per_sweep", i->sweeps ? i->lp_seconds / i->sweeps : 0);
    SETI("threads", i->threads);
    lua_pushstring(L, i->solver == RV_SOLVER_GLPK ? "glpk" : "fast");
    lua_setfield(L, -2, "solver");
    lua_pushstring(L, i->scheme == RV_SCHEME_VI ? "vi" : "pi");
    lua_setfield(L, -2, "scheme");
    lua_pushboolean(L, i->gauss_seidel);
    lua_setfield(L, -2, "gauss_seidel");
    lua_createtable(L, 0, 6);
    SETI("solves", i->lp.solves);
    SETI("pure", i->lp.pure);
    SETI("support", i->lp.support);
    SETI("simplex", i->lp.simplex);
    SETI("glpk", i->lp.glpk);
    SETI("exact", i->lp.exact);
    lua_setfield(L, -2, "lp");
#undef SETN
#undef SETI
}

static void push_probs(lua_State *L, const double *p, int n)
{
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, p[i]);
        lua_rawseti(L, -2, i + 1);
    }
}

/* ------------------------------------------------- training options */

typedef struct progress_ctx {
    lua_State *L;
    int fn;      /* stack index of a progress function, or 0 */
    int print;   /* progress = true: a line on stderr */
    int failed;  /* the function raised: its message is on the stack */
    double last; /* last printed time */
} progress_ctx;

static int progress_cb(void *ud, const rv_train_info *info)
{
    progress_ctx *p = ud;
    if (p->print) {
        fprintf(stderr, "\rrivals: sweep %d (+%d eval) residual %.3e elapsed %.2fs   ",
                info->sweeps, info->eval_sweeps, info->residual, info->train_seconds);
        fflush(stderr);
        p->last = info->train_seconds;
        return 0;
    }
    lua_State *L = p->L;
    lua_pushvalue(L, p->fn);
    push_info(L, info);
    if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
        p->failed = 1; /* keep the message on the stack */
        return 1;
    }
    int stop = lua_type(L, -1) == LUA_TBOOLEAN && !lua_toboolean(L, -1);
    lua_pop(L, 1);
    return stop;
}

/* Reads the train options table at idx into o; sets up progress. */
static void check_train_opts(lua_State *L, int idx, rv_train_opts *o, progress_ctx *p,
                             const char *where)
{
    rv_train_opts_init(o);
    memset(p, 0, sizeof *p);
    p->L = L;
    if (lua_isnoneornil(L, idx)) return;
    luaL_checktype(L, idx, LUA_TTABLE);
    o->tolerance = rvl_opt_number(L, idx, "tolerance", o->tolerance, where);
    o->max_sweeps = (int)rvl_opt_integer(L, idx, "max_sweeps", o->max_sweeps, where);
    o->threads = (int)rvl_opt_integer(L, idx, "threads", 0, where);
    o->eval_sweeps = (int)rvl_opt_integer(L, idx, "eval_sweeps", o->eval_sweeps, where);
    o->gauss_seidel = rvl_opt_boolean(L, idx, "gauss_seidel", 0, where);
    const char *solver = rvl_opt_string(L, idx, "solver", "fast", where);
    if (strcmp(solver, "fast") == 0)
        o->solver = RV_SOLVER_FAST;
    else if (strcmp(solver, "glpk") == 0)
        o->solver = RV_SOLVER_GLPK;
    else
        rvl_errorf(L, "%s: field 'solver' must be \"fast\" or \"glpk\" (got \"%s\")", where,
                   solver);
    const char *scheme = rvl_opt_string(L, idx, "scheme", "pi", where);
    if (strcmp(scheme, "pi") == 0)
        o->scheme = RV_SCHEME_PI;
    else if (strcmp(scheme, "vi") == 0)
        o->scheme = RV_SCHEME_VI;
    else
        rvl_errorf(L, "%s: field 'scheme' must be \"pi\" or \"vi\" (got \"%s\")", where, scheme);
    int t = lua_getfield(L, idx, "progress");
    if (t == LUA_TFUNCTION) {
        p->fn = lua_gettop(L); /* stays on the stack during training */
        o->progress = progress_cb, o->progress_ud = p;
        return;
    }
    if (t == LUA_TBOOLEAN) {
        if (lua_toboolean(L, -1)) p->print = 1, o->progress = progress_cb, o->progress_ud = p;
    } else if (t != LUA_TNIL)
        rvl_errorf(L, "%s: field 'progress' must be a function or a boolean (got %s)", where,
                   lua_typename(L, t));
    lua_pop(L, 1);
}

static void finish_progress(lua_State *L, progress_ctx *p, int rc, const rv_error *err,
                            const char *where)
{
    if (p->print) fputc('\n', stderr);
    if (rc == RV_OK) return;
    if (p->failed) {
        rvl_errorf(L, "%s: progress function failed: %s", where, lua_tostring(L, -1));
    }
    rvl_raise(L, where, err);
}

/* ------------------------------------------------------ Lua rewards */

void rvl_reward_init(rvl_reward *c, lua_State *L, int fn, int acta, int actb)
{
    memset(c, 0, sizeof *c);
    c->L = L, c->fn = fn, c->acta = acta, c->actb = actb;
    lua_createtable(L, 0, 3);
    c->s = lua_gettop(L);
    lua_createtable(L, 0, 3);
    c->s2 = lua_gettop(L);
}

static void set_pose(lua_State *L, int t, const rv_pose *p)
{
    lua_pushnumber(L, p->x);
    lua_setfield(L, t, "x");
    lua_pushnumber(L, p->y);
    lua_setfield(L, t, "y");
    lua_pushnumber(L, p->th);
    lua_setfield(L, t, "theta");
}

int rvl_reward_call(void *ud, const rv_pose *s, const rv_pose *s2, int a, int b, double *r,
                    rv_error *err)
{
    rvl_reward *c = ud;
    lua_State *L = c->L;
    if (!c->have_s || s->x != c->last.x || s->y != c->last.y || s->th != c->last.th) {
        /* a new state gets a new table, so keeping s across states is safe */
        lua_createtable(L, 0, 3);
        set_pose(L, lua_gettop(L), s);
        lua_replace(L, c->s);
        c->last = *s, c->have_s = 1;
    }
    set_pose(L, c->s2, s2);
    lua_pushvalue(L, c->fn);
    lua_pushvalue(L, c->s);
    lua_pushvalue(L, c->s2);
    lua_rawgeti(L, c->acta, a + 1);
    lua_rawgeti(L, c->actb, b + 1);
    if (lua_pcall(L, 4, 1, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        rv_seterr(err, RV_ECALLBACK, "reward raised an error: %s", msg ? msg : "(not a string)");
        lua_pop(L, 1);
        return RV_ECALLBACK;
    }
    int isnum;
    *r = lua_tonumberx(L, -1, &isnum);
    if (!isnum || lua_type(L, -1) != LUA_TNUMBER) {
        rv_seterr(err, RV_ECALLBACK, "reward returned %s (a number is needed)",
                  luaL_typename(L, -1));
        lua_pop(L, 1);
        return RV_ECALLBACK;
    }
    lua_pop(L, 1);
    return RV_OK;
}

int rvl_model_reward(lua_State *L, int idx, rvl_reward *c)
{
    idx = lua_absindex(L, idx);
    if (lua_getiuservalue(L, idx, 1) != LUA_TFUNCTION) {
        lua_pop(L, 1);
        return 0;
    }
    int fn = lua_gettop(L);
    lua_getiuservalue(L, idx, 2);
    lua_getiuservalue(L, idx, 3);
    rvl_reward_init(c, L, fn, fn + 1, fn + 2);
    return 1;
}

/* --------------------------------------------------------- pose games */

static posegame_ud *check_posegame(lua_State *L, int idx)
{
    posegame_ud *u = luaL_checkudata(L, idx, POSEGAME);
    if (!u->g) rvl_errorf(L, "rivals: the game has been closed");
    return u;
}

static int posegame_gc(lua_State *L)
{
    posegame_ud *u = luaL_checkudata(L, 1, POSEGAME);
    rv_posegame_free(u->g);
    u->g = NULL;
    return 0;
}

/* Reads an action set description {name=, duration=, moves={{dx,dy,dtheta}..},
 * names={...}} into def; strings stay owned by the Lua table. */
static void read_set(lua_State *L, int idx, rv_actionset_def *s, rv_move *moves, const char **names,
                     const char *where)
{
    luaL_checktype(L, idx, LUA_TTABLE);
    s->name = rvl_opt_string(L, idx, "name", NULL, where);
    s->duration = rvl_opt_number(L, idx, "duration", 1.0, where);
    lua_getfield(L, idx, "moves");
    if (!lua_istable(L, -1)) rvl_errorf(L, "%s: action set has no moves", where);
    lua_Integer n = luaL_len(L, -1);
    if (n < 1 || n > 64)
        rvl_errorf(L, "%s: an action set needs 1 to 64 actions (got %d)", where, (int)n);
    s->n = (int)n;
    for (int i = 0; i < n; i++) {
        lua_rawgeti(L, -1, i + 1);
        if (!lua_istable(L, -1)) rvl_errorf(L, "%s: move %d is not a table", where, i + 1);
        int t = lua_gettop(L);
        moves[i].dx = field_number(L, t, "dx", where);
        moves[i].dy = field_number(L, t, "dy", where);
        moves[i].dth = field_number(L, t, "dtheta", where);
        lua_getfield(L, t, "name");
        names[i] = lua_isstring(L, -1) ? lua_tostring(L, -1) : NULL; /* held by the table */
        lua_pop(L, 2);
    }
    lua_pop(L, 1);
    s->moves = moves;
    s->names = names;
    for (int i = 0; i < n; i++)
        if (!names[i]) s->names = NULL;
}

static void read_def(lua_State *L, int idx, rv_posegame_def *d, rv_move *ma, rv_move *mb,
                     const char **na, const char **nb)
{
    const char *where = "rivals.game";
    luaL_checktype(L, idx, LUA_TTABLE);
    memset(d, 0, sizeof *d);
    d->name = rvl_opt_string(L, idx, "name", "game", where);
    lua_getfield(L, idx, "grid");
    if (!lua_istable(L, -1)) rvl_errorf(L, "%s: field 'grid' must be a table", where);
    int g = lua_gettop(L);
    d->grid.radius = field_number(L, g, "radius", where);
    d->grid.nx = field_int(L, g, "nx", where);
    d->grid.ny = field_int(L, g, "ny", where);
    d->grid.ntheta = field_int(L, g, "ntheta", where);
    lua_pop(L, 1);
    lua_getfield(L, idx, "a");
    read_set(L, lua_gettop(L), &d->a, ma, na, where);
    lua_pop(L, 1);
    lua_getfield(L, idx, "b");
    read_set(L, lua_gettop(L), &d->b, mb, nb, where);
    lua_pop(L, 1);
    d->discount = field_number(L, idx, "discount", where);
    const char *tr = rvl_opt_string(L, idx, "transition", "exact", where);
    if (strcmp(tr, "exact") == 0)
        d->transition = RV_TRANSITION_EXACT;
    else if (strcmp(tr, "paper") == 0)
        d->transition = RV_TRANSITION_PAPER;
    else
        rvl_errorf(L, "%s: field 'transition' must be \"exact\" or \"paper\" (got \"%s\")", where,
                   tr);
    const char *bi = rvl_opt_string(L, idx, "builtin", NULL, where);
    if (!bi)
        d->builtin = RV_REWARD_NONE;
    else if (strcmp(bi, "chase") == 0)
        d->builtin = RV_REWARD_CHASE;
    else if (strcmp(bi, "spring") == 0)
        d->builtin = RV_REWARD_SPRING;
    else if (strcmp(bi, "shoot") == 0)
        d->builtin = RV_REWARD_SHOOT;
    else
        rvl_errorf(L, "%s: unknown builtin reward \"%s\"", where, bi);
    d->builtin_param = rvl_opt_number(L, idx, "builtin_param", 0, where);
    double lim = rvl_opt_number(L, idx, "memory_limit", 0, where);
    if (!(lim >= 0)) rvl_errorf(L, "%s: field 'memory_limit' must be >= 0", where);
    d->memory_limit = lim >= 1.8e19 ? SIZE_MAX : (size_t)lim;
}

/* core.posegame(def) */
static int l_posegame(lua_State *L)
{
    rv_posegame_def d;
    rv_move ma[64], mb[64];
    const char *na[64], *nb[64];
    read_def(L, 1, &d, ma, mb, na, nb);
    posegame_ud *u = lua_newuserdatauv(L, sizeof *u, 3);
    u->g = NULL;
    luaL_setmetatable(L, POSEGAME);
    rv_error err;
    if (!(u->g = rv_posegame_new(&d, &err))) {
        char where[160];
        snprintf(where, sizeof where, "rivals.game '%s'", d.name);
        return rvl_raise(L, where, &err);
    }
    return 1;
}

/* core.posegame_estimate(def) -> bytes; raises if they would not fit */
static int l_posegame_estimate(lua_State *L)
{
    rv_posegame_def d;
    rv_move ma[64], mb[64];
    const char *na[64], *nb[64];
    read_def(L, 1, &d, ma, mb, na, nb);
    size_t bytes;
    rv_error err;
    if (rv_posegame_check(&d, &bytes, &err)) {
        char where[160];
        snprintf(where, sizeof where, "rivals.game '%s'", d.name);
        return rvl_raise(L, where, &err);
    }
    lua_pushnumber(L, (lua_Number)bytes);
    return 1;
}

static const char *game_where(lua_State *L, posegame_ud *u, char *buf, size_t len)
{
    (void)L;
    snprintf(buf, len, "rivals.game '%s'", rv_posegame_get_def(u->g)->name);
    return buf;
}

/* pg:compile(reward | nil, actions_a, actions_b) -> seconds; nil uses the builtin */
static int l_posegame_compile(lua_State *L)
{
    posegame_ud *u = check_posegame(L, 1);
    char where[200];
    game_where(L, u, where, sizeof where);
    rv_error err;
    int rc;
    if (lua_isnil(L, 2)) {
        rc = rv_posegame_compile(u->g, NULL, NULL, &err);
    } else {
        luaL_checktype(L, 2, LUA_TFUNCTION);
        luaL_checktype(L, 3, LUA_TTABLE);
        luaL_checktype(L, 4, LUA_TTABLE);
        lua_settop(L, 4);
        rvl_reward c;
        rvl_reward_init(&c, L, 2, 3, 4);
        rc = rv_posegame_compile(u->g, rvl_reward_call, &c, &err);
        lua_settop(L, 4);
    }
    if (rc != RV_OK) {
        lua_Debug ar;
        if (!lua_isnil(L, 2)) {
            lua_pushvalue(L, 2);
            if (lua_getinfo(L, ">S", &ar)) {
                return rvl_errorf(L, "%s: reward (%s:%d) %s", where, ar.short_src, ar.linedefined,
                                  strncmp(err.msg, "reward ", 7) == 0 ? err.msg + 7 : err.msg);
            }
        }
        return rvl_raise(L, where, &err);
    }
    /* keep the reward and actions for runtime strategies */
    for (int i = 2; i <= 4; i++) {
        lua_pushvalue(L, i);
        lua_setiuservalue(L, 1, i - 1);
    }
    lua_pushnumber(L, rv_posegame_compile_seconds(u->g));
    return 1;
}

static model_ud *new_model_ud(lua_State *L)
{
    model_ud *m = lua_newuserdatauv(L, sizeof *m, 3);
    m->m = NULL;
    luaL_setmetatable(L, MODEL);
    return m;
}

/* pg:train(opts) -> model */
static int l_posegame_train(lua_State *L)
{
    posegame_ud *u = check_posegame(L, 1);
    char where[200];
    game_where(L, u, where, sizeof where);
    strncat(where, ": train", sizeof where - strlen(where) - 1);
    rv_train_opts o;
    progress_ctx p;
    check_train_opts(L, 2, &o, &p, where);
    model_ud *m = new_model_ud(L);
    int mi = lua_gettop(L);
    rv_error err;
    m->m = rv_posegame_train(u->g, &o, &err);
    finish_progress(L, &p, m->m ? RV_OK : err.code, &err, where);
    for (int i = 1; i <= 3; i++) {
        lua_getiuservalue(L, 1, i);
        lua_setiuservalue(L, mi, i);
    }
    lua_pushvalue(L, mi);
    return 1;
}

/* --------------------------------------------------------------- models */

rv_model *rvl_check_model(lua_State *L, int idx)
{
    model_ud *u = luaL_checkudata(L, idx, MODEL);
    if (!u->m) rvl_errorf(L, "rivals: the model has been closed");
    return u->m;
}

static int model_gc(lua_State *L)
{
    model_ud *u = luaL_checkudata(L, 1, MODEL);
    rv_model_free(u->m);
    u->m = NULL;
    return 0;
}

static rv_pose check_state(lua_State *L, int i)
{
    rv_pose s;
    s.x = luaL_checknumber(L, i);
    s.y = luaL_checknumber(L, i + 1);
    s.th = luaL_checknumber(L, i + 2);
    if (!isfinite(s.x) || !isfinite(s.y) || !isfinite(s.th))
        rvl_errorf(L, "rivals: state (x=%g, y=%g, theta=%g) must be finite", s.x, s.y, s.th);
    return s;
}

static int l_model_value(lua_State *L)
{
    rv_model *m = rvl_check_model(L, 1);
    lua_pushnumber(L, rv_model_value(m, check_state(L, 2)));
    return 1;
}

/* model:strategy(x, y, theta) -> v, pA, pB, Q */
static int l_model_strategy(lua_State *L)
{
    rv_model *m = rvl_check_model(L, 1);
    rv_pose s = check_state(L, 2);
    const rv_posegame_def *d = rv_model_def(m);
    double Q[64 * 64], x[64], y[64], v;
    rv_error err;
    rvl_reward c;
    int rc;
    lua_settop(L, 4);
    if (rvl_model_reward(L, 1, &c))
        rc = rv_model_strategy(m, s, rvl_reward_call, &c, NULL, Q, &v, x, y, &err);
    else
        rc = rv_model_strategy(m, s, NULL, NULL, NULL, Q, &v, x, y, &err);
    if (rc) return rvl_raise(L, "model:strategy", &err);
    lua_pushnumber(L, v);
    push_probs(L, x, d->a.n);
    push_probs(L, y, d->b.n);
    lua_createtable(L, d->a.n, 0);
    for (int a = 0; a < d->a.n; a++) {
        push_probs(L, Q + a * d->b.n, d->b.n);
        lua_rawseti(L, -2, a + 1);
    }
    return 4;
}

static int l_model_info(lua_State *L)
{
    push_info(L, rv_model_info(rvl_check_model(L, 1)));
    return 1;
}

static void push_set(lua_State *L, const rv_actionset_def *s)
{
    lua_createtable(L, 0, 4);
    lua_pushstring(L, s->name);
    lua_setfield(L, -2, "name");
    lua_pushnumber(L, s->duration);
    lua_setfield(L, -2, "duration");
    lua_createtable(L, s->n, 0);
    for (int i = 0; i < s->n; i++) {
        lua_createtable(L, 0, 4);
        lua_pushstring(L, s->names[i]);
        lua_setfield(L, -2, "name");
        lua_pushnumber(L, s->moves[i].dx);
        lua_setfield(L, -2, "dx");
        lua_pushnumber(L, s->moves[i].dy);
        lua_setfield(L, -2, "dy");
        lua_pushnumber(L, s->moves[i].dth);
        lua_setfield(L, -2, "dtheta");
        lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "moves");
}

/* model:def() -> { name, grid, a, b, discount, transition, builtin, ... } */
static int l_model_def(lua_State *L)
{
    rv_model *m = rvl_check_model(L, 1);
    const rv_posegame_def *d = rv_model_def(m);
    lua_createtable(L, 0, 8);
    lua_pushstring(L, d->name);
    lua_setfield(L, -2, "name");
    lua_createtable(L, 0, 4);
    lua_pushnumber(L, d->grid.radius);
    lua_setfield(L, -2, "radius");
    lua_pushinteger(L, d->grid.nx);
    lua_setfield(L, -2, "nx");
    lua_pushinteger(L, d->grid.ny);
    lua_setfield(L, -2, "ny");
    lua_pushinteger(L, d->grid.ntheta);
    lua_setfield(L, -2, "ntheta");
    lua_setfield(L, -2, "grid");
    push_set(L, &d->a);
    lua_setfield(L, -2, "a");
    push_set(L, &d->b);
    lua_setfield(L, -2, "b");
    lua_pushnumber(L, d->discount);
    lua_setfield(L, -2, "discount");
    lua_pushstring(L, d->transition == RV_TRANSITION_PAPER ? "paper" : "exact");
    lua_setfield(L, -2, "transition");
    static const char *const bn[] = {NULL, "chase", "spring", "shoot"};
    if (d->builtin != RV_REWARD_NONE) {
        lua_pushstring(L, bn[d->builtin]);
        lua_setfield(L, -2, "builtin");
        lua_pushnumber(L, d->builtin_param);
        lua_setfield(L, -2, "builtin_param");
    }
    lua_pushboolean(L, rv_model_rewards(m) != NULL);
    lua_setfield(L, -2, "has_rewards");
    lua_getiuservalue(L, 1, 1);
    lua_pushboolean(L, lua_isfunction(L, -1));
    lua_setfield(L, -3, "has_reward_function");
    lua_pop(L, 1);
    return 1;
}

/* model:cell_values() -> array of V at every cell centre (cell index + 1) */
static int l_model_values(lua_State *L)
{
    rv_model *m = rvl_check_model(L, 1);
    long n = rv_model_cells(m);
    const double *V = rv_model_values(m);
    lua_createtable(L, (int)(n < 0x7fffffff ? n : 0), 0);
    for (long i = 0; i < n; i++) {
        lua_pushnumber(L, V[i]);
        lua_rawseti(L, -2, (lua_Integer)i + 1);
    }
    return 1;
}

/* model:save(path [, with_rewards]) -> true | nil, msg */
static int l_model_save(lua_State *L)
{
    rv_model *m = rvl_check_model(L, 1);
    const char *path = luaL_checkstring(L, 2);
    int with_r;
    if (lua_isnoneornil(L, 3))
        with_r = rv_model_def(m)->builtin == RV_REWARD_NONE && rv_model_rewards(m) != NULL;
    else
        with_r = lua_toboolean(L, 3);
    rv_error err;
    if (rv_model_save(m, path, with_r, &err)) {
        if (err.code == RV_EINVAL) return rvl_raise(L, "model:save", &err);
        return rvl_fail(L, &err);
    }
    lua_pushboolean(L, 1);
    return 1;
}

/* model:set_reward(fn, actions_a, actions_b): the reward for runtime strategies */
static int l_model_set_reward(lua_State *L)
{
    rvl_check_model(L, 1);
    if (!lua_isnil(L, 2)) {
        luaL_checktype(L, 2, LUA_TFUNCTION);
        luaL_checktype(L, 3, LUA_TTABLE);
        luaL_checktype(L, 4, LUA_TTABLE);
    }
    lua_settop(L, 4);
    for (int i = 2; i <= 4; i++) {
        lua_pushvalue(L, i);
        lua_setiuservalue(L, 1, i - 1);
    }
    return 0;
}

/* core.load(path) -> model | nil, msg */
static int l_load(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    model_ud *u = new_model_ud(L);
    rv_error err;
    if (!(u->m = rv_model_load(path, &err))) return rvl_fail(L, &err);
    return 1;
}

/* ------------------------------------------------ general Markov games */

static int markov_gc(lua_State *L)
{
    markov_ud *u = luaL_checkudata(L, 1, MARKOV);
    rv_markov_free(u->g);
    u->g = NULL;
    return 0;
}

static int mmodel_gc(lua_State *L)
{
    mmodel_ud *u = luaL_checkudata(L, 1, MMODEL);
    rv_markov_model_free(u->m);
    u->m = NULL;
    return 0;
}

/* core.markov(n, na, nb, discount, transition, reward [, where]) -> game.
 * Calls transition(s, a, b) and reward(s, a, b) (1-based) for every triple. */
static int l_markov(lua_State *L)
{
    lua_Integer n = luaL_checkinteger(L, 1), na = luaL_checkinteger(L, 2),
                nb = luaL_checkinteger(L, 3);
    double gamma = luaL_checknumber(L, 4);
    luaL_checktype(L, 5, LUA_TFUNCTION);
    luaL_checktype(L, 6, LUA_TFUNCTION);
    const char *where = luaL_optstring(L, 7, "rivals.markov");
    lua_settop(L, 7);
    if (n < 1 || n > 2147483647 || na < 1 || na > 1024 || nb < 1 || nb > 1024)
        return rvl_errorf(L, "%s: bad sizes", where);
    markov_ud *u = lua_newuserdatauv(L, sizeof *u, 0);
    u->g = NULL;
    luaL_setmetatable(L, MARKOV);
    rv_error err;
    if (!(u->g = rv_markov_new((long)n, (int)na, (int)nb, gamma, &err)))
        return rvl_raise(L, where, &err);
    /* successor buffers live in a userdata so an error cannot leak them */
    size_t cap = 16;
    long *succ = NULL;
    double *prob = NULL;
    lua_pushnil(L); /* slot 9: the buffer userdata */
    int buf = lua_gettop(L);
    for (lua_Integer s = 1; s <= n; s++)
        for (lua_Integer a = 1; a <= na; a++)
            for (lua_Integer b = 1; b <= nb; b++) {
                lua_pushvalue(L, 6);
                lua_pushinteger(L, s), lua_pushinteger(L, a), lua_pushinteger(L, b);
                if (lua_pcall(L, 3, 1, 0) != LUA_OK)
                    return rvl_errorf(L, "%s: reward(%d, %d, %d) raised an error: %s", where,
                                      (int)s, (int)a, (int)b, lua_tostring(L, -1));
                int isnum;
                double r = lua_tonumberx(L, -1, &isnum);
                if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
                    return rvl_errorf(L, "%s: reward(%d, %d, %d) returned %s (a number is needed)",
                                      where, (int)s, (int)a, (int)b, luaL_typename(L, -1));
                if (!isfinite(r)) {
                    char vt[64];
                    return rvl_errorf(L, "%s: reward(%d, %d, %d) returned %s", where, (int)s,
                                      (int)a, (int)b, value_text(L, -1, vt, sizeof vt));
                }
                lua_pop(L, 1);
                lua_pushvalue(L, 5);
                lua_pushinteger(L, s), lua_pushinteger(L, a), lua_pushinteger(L, b);
                if (lua_pcall(L, 3, 1, 0) != LUA_OK)
                    return rvl_errorf(L, "%s: transition(%d, %d, %d) raised an error: %s", where,
                                      (int)s, (int)a, (int)b, lua_tostring(L, -1));
                int t = lua_gettop(L);
                if (!lua_istable(L, t))
                    return rvl_errorf(L,
                                      "%s: transition(%d, %d, %d) returned %s (a list of {state, "
                                      "probability} is needed)",
                                      where, (int)s, (int)a, (int)b, luaL_typename(L, t));
                lua_Integer k = luaL_len(L, t);
                if (k < 0 || k > 1000000)
                    return rvl_errorf(L, "%s: transition(%d, %d, %d) returned %d successors", where,
                                      (int)s, (int)a, (int)b, (int)k);
                if ((size_t)k > cap || !succ) {
                    while ((size_t)k > cap) cap *= 2;
                    void *p = lua_newuserdatauv(L, cap * (sizeof(long) + sizeof(double)), 0);
                    lua_replace(L, buf);
                    succ = p, prob = (double *)((char *)p + cap * sizeof(long));
                }
                double total = 0;
                for (lua_Integer i = 1; i <= k; i++) {
                    if (lua_rawgeti(L, t, i) != LUA_TTABLE)
                        return rvl_errorf(L,
                                          "%s: transition(%d, %d, %d): successor %d must be a "
                                          "table {state, probability}",
                                          where, (int)s, (int)a, (int)b, (int)i);
                    int e = lua_gettop(L);
                    lua_rawgeti(L, e, 1);
                    lua_rawgeti(L, e, 2);
                    int ok1, ok2;
                    lua_Integer s2 = lua_tointegerx(L, -2, &ok1);
                    double p = lua_tonumberx(L, -1, &ok2);
                    char vt[64];
                    if (!ok1 || s2 < 1 || s2 > n)
                        return rvl_errorf(L,
                                          "%s: transition(%d, %d, %d): successor %d has state %s, "
                                          "out of range 1..%d",
                                          where, (int)s, (int)a, (int)b, (int)i,
                                          value_text(L, -2, vt, sizeof vt), (int)n);
                    if (!ok2 || !(p >= 0) || !isfinite(p))
                        return rvl_errorf(L,
                                          "%s: transition(%d, %d, %d): successor %d has "
                                          "probability %s (must be a number >= 0)",
                                          where, (int)s, (int)a, (int)b, (int)i,
                                          value_text(L, -1, vt, sizeof vt));
                    total += p;
                    succ[i - 1] = (long)s2 - 1, prob[i - 1] = p;
                    lua_pop(L, 3);
                }
                if (total > 1 + 1e-12)
                    return rvl_errorf(L,
                                      "%s: transition(%d, %d, %d): probabilities sum to %.17g, "
                                      "more than 1",
                                      where, (int)s, (int)a, (int)b, total);
                lua_pop(L, 1);
                if (rv_markov_add(u->g, (long)s - 1, (int)a - 1, (int)b - 1, r, (int)k, succ, prob,
                                  &err))
                    return rvl_raise(L, where, &err);
            }
    lua_settop(L, 8);
    return 1;
}

static int l_markov_train(lua_State *L)
{
    markov_ud *u = luaL_checkudata(L, 1, MARKOV);
    if (!u->g) return rvl_errorf(L, "rivals: the game has been closed");
    const char *where = "rivals.markov: train";
    rv_train_opts o;
    progress_ctx p;
    check_train_opts(L, 2, &o, &p, where);
    mmodel_ud *m = lua_newuserdatauv(L, sizeof *m, 0);
    m->m = NULL;
    luaL_setmetatable(L, MMODEL);
    int mi = lua_gettop(L);
    rv_error err;
    m->m = rv_markov_train(u->g, &o, &err);
    finish_progress(L, &p, m->m ? RV_OK : err.code, &err, where);
    lua_pushvalue(L, mi);
    return 1;
}

static rv_markov_model *check_mmodel(lua_State *L)
{
    mmodel_ud *u = luaL_checkudata(L, 1, MMODEL);
    if (!u->m) rvl_errorf(L, "rivals: the model has been closed");
    return u->m;
}

static long check_mstate(lua_State *L, rv_markov_model *m)
{
    lua_Integer s = luaL_checkinteger(L, 2);
    long n = rv_markov_model_states(m);
    if (s < 1 || s > n)
        rvl_errorf(L, "rivals.markov: state %d is out of range 1..%d", (int)s, (int)n);
    return (long)s - 1;
}

static int l_mmodel_value(lua_State *L)
{
    rv_markov_model *m = check_mmodel(L);
    lua_pushnumber(L, rv_markov_model_value(m, check_mstate(L, m)));
    return 1;
}

static int l_mmodel_strategy(lua_State *L)
{
    rv_markov_model *m = check_mmodel(L);
    long s = check_mstate(L, m);
    int na, nb;
    rv_markov_model_actions(m, &na, &nb);
    double *buf = lua_newuserdatauv(L, (size_t)(na + nb) * sizeof(double), 0);
    double v;
    rv_error err;
    if (rv_markov_model_strategy(m, s, &v, buf, buf + na, &err))
        return rvl_raise(L, "rivals.markov: strategy", &err);
    lua_pushnumber(L, v);
    push_probs(L, buf, na);
    push_probs(L, buf + na, nb);
    return 3;
}

static int l_mmodel_info(lua_State *L)
{
    push_info(L, rv_markov_model_info(check_mmodel(L)));
    return 1;
}

/* ------------------------------------------------------------------ RNG */

static rv_rng *check_rng(lua_State *L)
{
    return luaL_checkudata(L, 1, RNG);
}

/* core.rng(seed) */
static int l_rng(lua_State *L)
{
    lua_Integer seed = luaL_optinteger(L, 1, 0);
    rv_rng *r = lua_newuserdatauv(L, sizeof *r, 0);
    rv_rng_seed(r, (uint64_t)seed);
    luaL_setmetatable(L, RNG);
    return 1;
}

static int l_rng_uniform(lua_State *L)
{
    lua_pushnumber(L, rv_rng_uniform(check_rng(L)));
    return 1;
}

/* rng:pick(p) -> 1-based index sampled from the probabilities p */
static int l_rng_pick(lua_State *L)
{
    rv_rng *r = check_rng(L);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_Integer n = luaL_len(L, 2);
    if (n < 1 || n > 4096) return rvl_errorf(L, "rng:pick: needs 1 to 4096 probabilities");
    double p[4096];
    for (lua_Integer i = 1; i <= n; i++) {
        lua_rawgeti(L, 2, i);
        int ok;
        p[i - 1] = lua_tonumberx(L, -1, &ok);
        if (!ok || !(p[i - 1] >= 0) || !isfinite(p[i - 1]))
            return rvl_errorf(L, "rng:pick: p[%d] must be a finite number >= 0", (int)i);
        lua_pop(L, 1);
    }
    lua_pushinteger(L, rv_rng_pick(r, p, (int)n) + 1);
    return 1;
}

static int l_rng_seed(lua_State *L)
{
    rv_rng_seed(check_rng(L), (uint64_t)luaL_checkinteger(L, 2));
    return 0;
}

/* ----------------------------------------------------------- pose helpers */

static rv_pose opt_pose(lua_State *L, int idx, const char *a, const char *b, const char *c)
{
    luaL_checktype(L, idx, LUA_TTABLE);
    rv_pose p;
    p.x = field_number(L, idx, a, "rivals");
    p.y = field_number(L, idx, b, "rivals");
    p.th = field_number(L, idx, c, "rivals");
    return p;
}

static void push_pose(lua_State *L, rv_pose p, const char *a, const char *b, const char *c)
{
    lua_createtable(L, 0, 3);
    lua_pushnumber(L, p.x);
    lua_setfield(L, -2, a);
    lua_pushnumber(L, p.y);
    lua_setfield(L, -2, b);
    lua_pushnumber(L, p.th);
    lua_setfield(L, -2, c);
}

static rv_move check_move(lua_State *L, int idx)
{
    rv_pose p = opt_pose(L, idx, "dx", "dy", "dtheta");
    rv_move m = {p.x, p.y, p.th};
    return m;
}

/* core.transition(s, a, b [, "paper"]) -> s2 ; s = {x,y,theta}, a/b = {dx,dy,dtheta} */
static int l_transition(lua_State *L)
{
    rv_pose s = opt_pose(L, 1, "x", "y", "theta");
    rv_move a = check_move(L, 2), b = check_move(L, 3);
    const char *kind = luaL_optstring(L, 4, "exact");
    push_pose(L, strcmp(kind, "paper") == 0 ? rv_transition_paper(s, a, b) : rv_transition(s, a, b),
              "x", "y", "theta");
    return 1;
}

/* core.compose(w, m) -> world pose {x, y, phi} */
static int l_compose(lua_State *L)
{
    rv_pose w = opt_pose(L, 1, "x", "y", "phi");
    push_pose(L, rv_pose_compose(w, check_move(L, 2)), "x", "y", "phi");
    return 1;
}

/* core.pair_state(A, B) -> {x, y, theta}: B's world pose in A's frame */
static int l_pair_state(lua_State *L)
{
    rv_pose A = opt_pose(L, 1, "x", "y", "phi"), B = opt_pose(L, 2, "x", "y", "phi");
    push_pose(L, rv_pair_state(A, B), "x", "y", "theta");
    return 1;
}

static rv_grid check_grid(lua_State *L, int idx)
{
    luaL_checktype(L, idx, LUA_TTABLE);
    rv_grid g;
    g.radius = field_number(L, idx, "radius", "grid");
    g.nx = field_int(L, idx, "nx", "grid");
    g.ny = field_int(L, idx, "ny", "grid");
    g.ntheta = field_int(L, idx, "ntheta", "grid");
    rv_error err;
    if (rv_grid_check(&g, &err)) rvl_raise(L, "rivals.grid", &err);
    return g;
}

/* core.grid_weights(grid, x, y, theta) -> cells (1-based), weights */
static int l_grid_weights(lua_State *L)
{
    rv_grid g = check_grid(L, 1);
    rv_pose s = check_state(L, 2);
    long idx[8];
    double w[8];
    rv_grid_weights(&g, s, idx, w);
    lua_createtable(L, 8, 0);
    lua_createtable(L, 8, 0);
    for (int c = 0; c < 8; c++) {
        lua_pushinteger(L, idx[c] + 1);
        lua_rawseti(L, -3, c + 1);
        lua_pushnumber(L, w[c]);
        lua_rawseti(L, -2, c + 1);
    }
    return 2;
}

/* core.grid_centre(grid, cell) -> x, y, theta (cell 1-based) */
static int l_grid_centre(lua_State *L)
{
    rv_grid g = check_grid(L, 1);
    lua_Integer c = luaL_checkinteger(L, 2);
    if (c < 1 || c > rv_grid_cells(&g))
        return rvl_errorf(L, "rivals.grid: cell %d out of range", (int)c);
    rv_pose s = rv_grid_centre(&g, (long)c - 1);
    lua_pushnumber(L, s.x);
    lua_pushnumber(L, s.y);
    lua_pushnumber(L, s.th);
    return 3;
}

/* core.grid_interp(grid, values, x, y, theta) */
static int l_grid_interp(lua_State *L)
{
    rv_grid g = check_grid(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    rv_pose s = check_state(L, 3);
    long idx[8];
    double w[8], v = 0;
    rv_grid_weights(&g, s, idx, w);
    for (int c = 0; c < 8; c++) {
        lua_rawgeti(L, 2, idx[c] + 1);
        v += w[c] * luaL_checknumber(L, -1);
        lua_pop(L, 1);
    }
    lua_pushnumber(L, v);
    return 1;
}

/* ------------------------------------------------------------ register */

static int noop_gc(lua_State *L)
{
    (void)L;
    return 0;
}

void rvl_open_model(lua_State *L)
{
    static const luaL_Reg pg[] = {
        {"compile", l_posegame_compile}, {"train", l_posegame_train}, {NULL, NULL}};
    static const luaL_Reg model[] = {{"value", l_model_value},
                                     {"strategy", l_model_strategy},
                                     {"info", l_model_info},
                                     {"def", l_model_def},
                                     {"cell_values", l_model_values},
                                     {"save", l_model_save},
                                     {"set_reward", l_model_set_reward},
                                     {NULL, NULL}};
    static const luaL_Reg mk[] = {{"train", l_markov_train}, {NULL, NULL}};
    static const luaL_Reg mm[] = {{"value", l_mmodel_value},
                                  {"strategy", l_mmodel_strategy},
                                  {"info", l_mmodel_info},
                                  {NULL, NULL}};
    static const luaL_Reg rng[] = {
        {"uniform", l_rng_uniform}, {"pick", l_rng_pick}, {"seed", l_rng_seed}, {NULL, NULL}};
    rvl_new_class(L, POSEGAME, pg, posegame_gc);
    rvl_new_class(L, MODEL, model, model_gc);
    rvl_new_class(L, MARKOV, mk, markov_gc);
    rvl_new_class(L, MMODEL, mm, mmodel_gc);
    rvl_new_class(L, RNG, rng, noop_gc);
    static const luaL_Reg fns[] = {{"posegame", l_posegame},
                                   {"posegame_estimate", l_posegame_estimate},
                                   {"load", l_load},
                                   {"markov", l_markov},
                                   {"rng", l_rng},
                                   {"transition", l_transition},
                                   {"compose", l_compose},
                                   {"pair_state", l_pair_state},
                                   {"grid_weights", l_grid_weights},
                                   {"grid_centre", l_grid_centre},
                                   {"grid_interp", l_grid_interp},
                                   {NULL, NULL}};
    luaL_setfuncs(L, fns, 0);
}
