/*
 * lua_scene.c - the Lua binding of the scene part (registered by
 * rvl_open_scene): core.scene_new(opts) makes a scene userdata (class
 * "rivals.scene.core") whose methods add sets, model pairings and
 * characters, step it and read back characters, decisions, events, bullets
 * and frames; core.png_write writes a picture.  lua/rivals/scene.lua checks
 * the user's definition and builds on these; indices here are 1-based.
 *
 * The userdata's first user value is a table holding what the C scene
 * points into (models) and the choose_opponent function, so that nothing is
 * collected while the scene lives.  Lua callbacks (rewards, the chooser) run
 * under lua_pcall: an error in them becomes a core error code, never a
 * longjmp through the scene engine.
 */
#include "rvl.h"

#include <stdlib.h>
#include <string.h>

#define SCENE "rivals.scene.core"
#define MAX_PAIRS 64

typedef struct lpair {
    int model_slot; /* key of the model in the user value table */
    int has_reward; /* the model carries a Lua reward function */
    rvl_reward rc;
} lpair;

typedef struct scene_ud {
    rv_scene *sc;
    lua_State *L; /* the state of the running step (for callbacks) */
    int running;  /* a step is under way: callbacks must not re-enter it */
    int chooser_idx;
    int npairs;
    lpair *pairs[MAX_PAIRS];
} scene_ud;

static scene_ud *check_scene(lua_State *L, int idx)
{
    scene_ud *u = luaL_checkudata(L, idx, SCENE);
    if (!u->sc) luaL_error(L, "rivals.scene: the scene has been closed");
    return u;
}

/* A scene that callbacks may not change (or free) while it steps. */
static scene_ud *check_idle(lua_State *L, int idx)
{
    scene_ud *u = check_scene(L, idx);
    if (u->running) luaL_error(L, "rivals.scene: the scene cannot change inside its own callbacks");
    return u;
}

static int scene_gc(lua_State *L)
{
    scene_ud *u = luaL_checkudata(L, 1, SCENE);
    if (u->running)
        return luaL_error(L, "rivals.scene: the scene cannot close inside its own callbacks");
    rv_scene_free(u->sc);
    u->sc = NULL;
    for (int i = 0; i < u->npairs; i++) free(u->pairs[i]);
    u->npairs = 0;
    return 0;
}

static double num_field(lua_State *L, int t, const char *key, double dflt)
{
    return rvl_opt_number(L, t, key, dflt, "rivals.scene");
}

/* core.scene_new{ seed=, radius=, capture_radius=, fire_interval=,
 * bullet_speed=, bullet_range=, hit_radius=, fps=, substep= } */
static int l_scene_new(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    rv_scene_opts o;
    rv_scene_opts_init(&o);
    lua_Integer seed = rvl_opt_integer(L, 1, "seed", 1, "rivals.scene");
    o.seed = (uint64_t)seed;
    o.radius = num_field(L, 1, "radius", o.radius);
    o.capture_radius = num_field(L, 1, "capture_radius", o.capture_radius);
    o.fire_interval = num_field(L, 1, "fire_interval", o.fire_interval);
    o.bullet_speed = num_field(L, 1, "bullet_speed", o.bullet_speed);
    o.bullet_range = num_field(L, 1, "bullet_range", o.bullet_range);
    o.hit_radius = num_field(L, 1, "hit_radius", o.hit_radius);
    o.fps = num_field(L, 1, "fps", o.fps);
    o.substep = num_field(L, 1, "substep", o.substep);
    scene_ud *u = lua_newuserdatauv(L, sizeof *u, 1);
    memset(u, 0, sizeof *u);
    lua_newtable(L);
    lua_setiuservalue(L, -2, 1);
    rv_error err;
    rv_scene *sc = rv_scene_new(&o, &err);
    if (!sc) return rvl_raise(L, "rivals.scene", &err);
    u->sc = sc;
    luaL_setmetatable(L, SCENE); /* only now: __gc never sees a half-made scene */
    return 1;
}

static rv_pose read_pose(lua_State *L, int t, const char *kx, const char *ky, const char *kt,
                         const char *where, int k)
{
    rv_pose p;
    const char *keys[3] = {kx, ky, kt};
    double *dst[3] = {&p.x, &p.y, &p.th};
    for (int i = 0; i < 3; i++) {
        int ty = lua_getfield(L, t, keys[i]);
        if (ty != LUA_TNUMBER)
            luaL_error(L, "%s: item %d field '%s' must be a number (got %s)", where, k, keys[i],
                       lua_typename(L, ty));
        *dst[i] = lua_tonumber(L, -1);
        lua_pop(L, 1);
    }
    return p;
}

/* sc:add_set(name, moves, duration) -> set index; moves = {{dx=,dy=,dtheta=}..} */
static int l_add_set(lua_State *L)
{
    scene_ud *u = check_idle(L, 1);
    const char *name = luaL_checkstring(L, 2);
    luaL_checktype(L, 3, LUA_TTABLE);
    double duration = luaL_checknumber(L, 4);
    lua_Integer n = luaL_len(L, 3);
    if (n < 1 || n > 64) return luaL_error(L, "rivals.scene: set '%s' needs 1 to 64 actions", name);
    rv_move moves[64];
    for (int i = 0; i < n; i++) {
        lua_rawgeti(L, 3, i + 1);
        if (!lua_istable(L, -1))
            return luaL_error(L, "rivals.scene: set '%s' action %d is not a table", name, i + 1);
        rv_pose p = read_pose(L, lua_gettop(L), "dx", "dy", "dtheta", "rivals.scene set", i + 1);
        moves[i] = (rv_move){p.x, p.y, p.th};
        lua_pop(L, 1);
    }
    rv_error err;
    int k = rv_scene_add_set(u->sc, name, (int)n, moves, duration, &err);
    if (k < 0) return rvl_raise(L, "rivals.scene", &err);
    lua_pushinteger(L, k + 1);
    return 1;
}

/* sc:set_path(set, action, poses) with poses = {{x=,y=,theta=}..} */
static int l_set_path(lua_State *L)
{
    scene_ud *u = check_idle(L, 1);
    int set = (int)luaL_checkinteger(L, 2) - 1, action = (int)luaL_checkinteger(L, 3) - 1;
    luaL_checktype(L, 4, LUA_TTABLE);
    lua_Integer n = luaL_len(L, 4);
    if (n < 2 || n > 1000000)
        return luaL_error(L, "rivals.scene: a root path needs 2 to 1000000 poses (got %d)", (int)n);
    rv_pose *p = lua_newuserdatauv(L, (size_t)n * sizeof *p, 0); /* freed by the GC */
    for (int i = 0; i < n; i++) {
        lua_rawgeti(L, 4, i + 1);
        if (!lua_istable(L, -1))
            return luaL_error(L, "rivals.scene: root path pose %d is not a table", i + 1);
        p[i] = read_pose(L, lua_gettop(L), "x", "y", "theta", "rivals.scene root path", i + 1);
        lua_pop(L, 1);
    }
    rv_error err;
    if (rv_scene_set_path(u->sc, set, action, (int)n, p, &err))
        return rvl_raise(L, "rivals.scene", &err);
    return 0;
}

/* sc:add_model(set_a, set_b, model) */
static int l_add_model(lua_State *L)
{
    scene_ud *u = check_idle(L, 1);
    int a = (int)luaL_checkinteger(L, 2) - 1, b = (int)luaL_checkinteger(L, 3) - 1;
    rv_model *m = rvl_check_model(L, 4);
    if (u->npairs >= MAX_PAIRS)
        return luaL_error(L, "rivals.scene: at most %d pairings are supported", MAX_PAIRS);
    lpair *p = calloc(1, sizeof *p);
    if (!p) return luaL_error(L, "rivals.scene: out of memory");
    u->pairs[u->npairs++] = p;
    lua_getiuservalue(L, 1, 1);
    p->model_slot = (int)luaL_len(L, -1) + 1;
    lua_pushvalue(L, 4);
    lua_rawseti(L, -2, p->model_slot);
    lua_pop(L, 1);
    p->has_reward = lua_getiuservalue(L, 4, 1) == LUA_TFUNCTION;
    lua_pop(L, 1);
    rv_error err;
    if (rv_scene_add_model(u->sc, a, b, m, p->has_reward ? rvl_reward_call : NULL,
                           p->has_reward ? &p->rc : NULL, &err))
        return rvl_raise(L, "rivals.scene", &err);
    return 0;
}

/* sc:add_character(team "A"|"B", set, x, y, phi) -> id */
static int l_add_character(lua_State *L)
{
    scene_ud *u = check_idle(L, 1);
    const char *team = luaL_checkstring(L, 2);
    int set = (int)luaL_checkinteger(L, 3) - 1;
    rv_pose w = {luaL_checknumber(L, 4), luaL_checknumber(L, 5), luaL_checknumber(L, 6)};
    int t = strcmp(team, "A") == 0 ? RV_TEAM_A : (strcmp(team, "B") == 0 ? RV_TEAM_B : -1);
    if (t < 0) return luaL_error(L, "rivals.scene: team must be \"A\" or \"B\" (got \"%s\")", team);
    rv_error err;
    int k = rv_scene_add_character(u->sc, t, set, w, &err);
    if (k < 0) return rvl_raise(L, "rivals.scene", &err);
    lua_pushinteger(L, k + 1);
    return 1;
}

static void set_num(lua_State *L, const char *k, double v)
{
    lua_pushnumber(L, v);
    lua_setfield(L, -2, k);
}

static void set_int(lua_State *L, const char *k, lua_Integer v)
{
    lua_pushinteger(L, v);
    lua_setfield(L, -2, k);
}

static void push_state(lua_State *L, rv_pose s)
{
    lua_createtable(L, 0, 3);
    set_num(L, "x", s.x);
    set_num(L, "y", s.y);
    set_num(L, "theta", s.th);
}

static const char *team_name(int t)
{
    return t == RV_TEAM_A ? "A" : "B";
}

/* The chooser: calls fn(me, candidates) under pcall; me = {id, team, x, y,
 * phi}, candidates = {{id=, value=, distance=, state={x,y,theta}}..} best
 * first; the result is an id or nil (default rule). */
static int lua_chooser(void *ud, const rv_scene *sc, int who, const rv_scene_candidate *cand, int n,
                       int *choice, rv_error *err)
{
    scene_ud *u = ud;
    lua_State *L = u->L;
    if (!lua_checkstack(L, 8)) return rv_seterr(err, RV_ENOMEM, "Lua stack overflow");
    rv_scene_char c;
    rv_scene_character(sc, who, &c);
    lua_pushvalue(L, u->chooser_idx);
    lua_createtable(L, 0, 6);
    set_int(L, "id", who + 1);
    lua_pushstring(L, team_name(c.team));
    lua_setfield(L, -2, "team");
    set_num(L, "x", c.pose.x);
    set_num(L, "y", c.pose.y);
    set_num(L, "phi", c.pose.th);
    lua_pushstring(L, rv_scene_set_name(sc, c.set));
    lua_setfield(L, -2, "set");
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; k++) {
        lua_createtable(L, 0, 4);
        set_int(L, "id", cand[k].id + 1);
        set_num(L, "value", cand[k].value);
        set_num(L, "distance", cand[k].distance);
        push_state(L, cand[k].state);
        lua_setfield(L, -2, "state");
        lua_rawseti(L, -2, k + 1);
    }
    if (lua_pcall(L, 2, 1, 0) != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        rv_seterr(err, RV_ECALLBACK, "choose_opponent raised an error for character %d: %s",
                  who + 1, msg ? msg : "(not a string)");
        lua_pop(L, 1);
        return RV_ECALLBACK;
    }
    int ok = 0;
    lua_Integer id = 0;
    if (lua_isnil(L, -1)) {
        *choice = -1;
        ok = 1;
    } else if (lua_type(L, -1) == LUA_TNUMBER) {
        id = lua_tointegerx(L, -1, &ok);
        *choice = ok && id >= 1 && id <= rv_scene_count(sc) ? (int)id - 1 : -2;
        if (*choice == -2) ok = 0;
    }
    if (!ok) {
        const char *got =
            lua_type(L, -1) == LUA_TNUMBER ? lua_tostring(L, -1) : luaL_typename(L, -1);
        rv_seterr(err, RV_ECALLBACK,
                  "choose_opponent for character %d must return a character index or nil "
                  "(got %s)",
                  who + 1, got);
        lua_pop(L, 1);
        return RV_ECALLBACK;
    }
    lua_pop(L, 1);
    return RV_OK;
}

/* sc:set_chooser(fn | nil) */
static int l_set_chooser(lua_State *L)
{
    scene_ud *u = check_idle(L, 1);
    if (!lua_isnoneornil(L, 2)) luaL_checktype(L, 2, LUA_TFUNCTION);
    lua_getiuservalue(L, 1, 1);
    lua_pushvalue(L, 2);
    lua_setfield(L, -2, "chooser");
    lua_pop(L, 1);
    rv_scene_set_chooser(u->sc, lua_isnoneornil(L, 2) ? NULL : lua_chooser, u);
    return 0;
}

/* Pushes what the callbacks need for one call into the core, which then
 * runs with these stack slots alive. */
static void prepare_callbacks(lua_State *L, scene_ud *u)
{
    u->L = L;
    luaL_checkstack(L, 8 + 6 * u->npairs, "rivals.scene");
    lua_getiuservalue(L, 1, 1);
    int tab = lua_gettop(L);
    lua_getfield(L, tab, "chooser");
    u->chooser_idx = lua_gettop(L);
    for (int i = 0; i < u->npairs; i++) {
        lpair *p = u->pairs[i];
        if (!p->has_reward) continue;
        lua_rawgeti(L, tab, p->model_slot);
        if (!rvl_model_reward(L, lua_gettop(L), &p->rc))
            luaL_error(L, "rivals.scene: a model lost its reward function");
    }
}

static int run(lua_State *L, int once)
{
    scene_ud *u = check_idle(L, 1);
    double t_end = once ? 0 : luaL_checknumber(L, 2);
    lua_settop(L, 2);
    prepare_callbacks(L, u);
    rv_error err;
    u->running = 1;
    int rc = once ? rv_scene_step(u->sc, &err) : rv_scene_run_until(u->sc, t_end, &err);
    u->running = 0;
    u->L = NULL;
    if (rc) return rvl_raise(L, once ? "scene:step" : "scene:run", &err);
    lua_pushboolean(L, !rv_scene_over(u->sc));
    return 1;
}

/* sc:step() -> true while the scene goes on */
static int l_step(lua_State *L)
{
    return run(L, 1);
}
/* sc:run_until(t) -> true while the scene goes on */
static int l_run_until(lua_State *L)
{
    return run(L, 0);
}

static int l_time(lua_State *L)
{
    lua_pushnumber(L, rv_scene_time(check_scene(L, 1)->sc));
    return 1;
}

static int l_over(lua_State *L)
{
    lua_pushboolean(L, rv_scene_over(check_scene(L, 1)->sc));
    return 1;
}

static int l_count(lua_State *L)
{
    lua_pushinteger(L, rv_scene_count(check_scene(L, 1)->sc));
    return 1;
}

static int check_char(lua_State *L, const rv_scene *sc, int idx)
{
    lua_Integer i = luaL_checkinteger(L, idx);
    if (i < 1 || i > rv_scene_count(sc))
        luaL_error(L, "rivals.scene: no character %d (the scene has %d)", (int)i,
                   rv_scene_count(sc));
    return (int)i - 1;
}

static const char *status_name(rv_scene_status s)
{
    return s == RV_ACTIVE ? "active" : (s == RV_CAUGHT ? "caught" : "hit");
}

/* sc:character(i) -> { team, set, status, stop_time, x, y, phi, start, opponent, switches,
 * decisions } */
static int l_character(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    int i = check_char(L, u->sc, 2);
    rv_scene_char c;
    rv_scene_character(u->sc, i, &c);
    lua_createtable(L, 0, 12);
    set_int(L, "id", i + 1);
    lua_pushstring(L, team_name(c.team));
    lua_setfield(L, -2, "team");
    lua_pushstring(L, rv_scene_set_name(u->sc, c.set));
    lua_setfield(L, -2, "set");
    lua_pushstring(L, status_name(c.status));
    lua_setfield(L, -2, "status");
    if (c.status != RV_ACTIVE) set_num(L, "stop_time", c.stop_time);
    set_num(L, "x", c.pose.x);
    set_num(L, "y", c.pose.y);
    set_num(L, "phi", c.pose.th);
    lua_createtable(L, 0, 3);
    set_num(L, "x", c.start.x);
    set_num(L, "y", c.start.y);
    set_num(L, "phi", c.start.th);
    lua_setfield(L, -2, "start");
    if (c.opponent >= 0) set_int(L, "opponent", c.opponent + 1);
    set_int(L, "switches", c.switches);
    set_int(L, "decisions", c.ndecisions);
    return 1;
}

/* sc:decisions(i) -> {{time, x, y, phi, opponent, state, value, action, strategy}..} */
static int l_decisions(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    int i = check_char(L, u->sc, 2);
    long n;
    const rv_scene_decision *d = rv_scene_decisions(u->sc, i, &n);
    const double *strat = rv_scene_strategies(u->sc);
    rv_scene_char c;
    rv_scene_character(u->sc, i, &c);
    int na = rv_scene_set_size(u->sc, c.set);
    lua_createtable(L, (int)n, 0);
    for (long k = 0; k < n; k++) {
        lua_createtable(L, 0, 9);
        set_num(L, "time", d[k].time);
        set_num(L, "x", d[k].pose.x);
        set_num(L, "y", d[k].pose.y);
        set_num(L, "phi", d[k].pose.th);
        set_int(L, "opponent", d[k].opponent + 1);
        push_state(L, d[k].state);
        lua_setfield(L, -2, "state");
        set_num(L, "value", d[k].value);
        set_int(L, "action", d[k].action + 1);
        lua_createtable(L, na, 0);
        for (int a = 0; a < na; a++) {
            lua_pushnumber(L, strat[d[k].strategy + a]);
            lua_rawseti(L, -2, a + 1);
        }
        lua_setfield(L, -2, "strategy");
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    return 1;
}

/* sc:events() -> {{type = "fired"|"hit"|"caught", time, who, other, bullet, x, y}..} */
static int l_events(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    long n;
    const rv_scene_event *e = rv_scene_events(u->sc, &n);
    static const char *const kind[] = {"fired", "hit", "caught"};
    lua_createtable(L, (int)n, 0);
    for (long k = 0; k < n; k++) {
        lua_createtable(L, 0, 7);
        lua_pushstring(L, kind[e[k].kind]);
        lua_setfield(L, -2, "type");
        set_num(L, "time", e[k].time);
        set_int(L, "who", e[k].who + 1);
        if (e[k].other >= 0) set_int(L, "other", e[k].other + 1);
        if (e[k].bullet >= 0) set_int(L, "bullet", e[k].bullet + 1);
        set_num(L, "x", e[k].x);
        set_num(L, "y", e[k].y);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    return 1;
}

/* sc:bullets() -> {{shooter, target, t0, t1, x0, y0, phi}..} */
static int l_bullets(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    long n;
    const rv_scene_bullet *b = rv_scene_bullets(u->sc, &n);
    lua_createtable(L, (int)n, 0);
    for (long k = 0; k < n; k++) {
        lua_createtable(L, 0, 7);
        set_int(L, "shooter", b[k].shooter + 1);
        if (b[k].target >= 0) set_int(L, "target", b[k].target + 1);
        set_num(L, "t0", b[k].t0);
        set_num(L, "t1", b[k].t1);
        set_num(L, "x0", b[k].x0);
        set_num(L, "y0", b[k].y0);
        set_num(L, "phi", b[k].phi);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    return 1;
}

/* sc:frames(i) -> {{x, y, phi}..} of character i at 0, 1/fps, 2/fps, ... */
static int l_frames(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    int i = check_char(L, u->sc, 2), n = rv_scene_count(u->sc);
    long nf;
    const rv_pose *f = rv_scene_frames(u->sc, &nf);
    lua_createtable(L, (int)nf, 0);
    for (long k = 0; k < nf; k++) {
        const rv_pose *p = &f[k * n + i];
        lua_createtable(L, 3, 0);
        lua_pushnumber(L, p->x);
        lua_rawseti(L, -2, 1);
        lua_pushnumber(L, p->y);
        lua_rawseti(L, -2, 2);
        lua_pushnumber(L, p->th);
        lua_rawseti(L, -2, 3);
        lua_rawseti(L, -2, (lua_Integer)k + 1);
    }
    return 1;
}

static int l_stats(lua_State *L)
{
    scene_ud *u = check_scene(L, 1);
    const rv_scene_stats *s = rv_scene_get_stats(u->sc);
    lua_createtable(L, 0, 5);
    set_int(L, "decisions", s->decisions);
    set_int(L, "solves", s->solves);
    set_int(L, "rounds", s->rounds);
    set_num(L, "decision_seconds", s->decision_seconds);
    set_num(L, "sim_seconds", s->sim_seconds);
    return 1;
}

/* core.move_arc(dx, dy, dtheta, u) -> x, y, theta */
static int l_move_arc(lua_State *L)
{
    rv_move m = {luaL_checknumber(L, 1), luaL_checknumber(L, 2), luaL_checknumber(L, 3)};
    rv_pose p = rv_move_arc(m, luaL_checknumber(L, 4));
    lua_pushnumber(L, p.x);
    lua_pushnumber(L, p.y);
    lua_pushnumber(L, p.th);
    return 3;
}

/* core.png_write(path, width, height, channels, pixels) -> true | nil, msg */
static int l_png_write(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    lua_Integer w = luaL_checkinteger(L, 2), h = luaL_checkinteger(L, 3);
    lua_Integer ch = luaL_checkinteger(L, 4);
    size_t len;
    const char *px = luaL_checklstring(L, 5, &len);
    rv_error err;
    if (w < 1 || h < 1 || w > 65536 || h > 65536 || (ch != 3 && ch != 4))
        return luaL_error(L, "rivals.png: bad image size %dx%d with %d channels", (int)w, (int)h,
                          (int)ch);
    if ((lua_Integer)len != w * h * ch)
        return luaL_error(L, "rivals.png: %dx%dx%d image needs %d bytes of pixels (got %d)", (int)w,
                          (int)h, (int)ch, (int)(w * h * ch), (int)len);
    if (rv_png_write(path, (int)w, (int)h, (int)ch, (const uint8_t *)px, &err))
        return err.code == RV_EINVAL ? rvl_raise(L, "rivals.png", &err) : rvl_fail(L, &err);
    lua_pushboolean(L, 1);
    return 1;
}

void rvl_open_scene(lua_State *L)
{
    static const luaL_Reg methods[] = {{"add_set", l_add_set},
                                       {"set_path", l_set_path},
                                       {"add_model", l_add_model},
                                       {"add_character", l_add_character},
                                       {"set_chooser", l_set_chooser},
                                       {"step", l_step},
                                       {"run_until", l_run_until},
                                       {"time", l_time},
                                       {"over", l_over},
                                       {"count", l_count},
                                       {"character", l_character},
                                       {"decisions", l_decisions},
                                       {"events", l_events},
                                       {"bullets", l_bullets},
                                       {"frames", l_frames},
                                       {"stats", l_stats},
                                       {"close", scene_gc},
                                       {NULL, NULL}};
    rvl_new_class(L, SCENE, methods, scene_gc);
    static const luaL_Reg fns[] = {{"scene_new", l_scene_new},
                                   {"png_write", l_png_write},
                                   {"move_arc", l_move_arc},
                                   {NULL, NULL}};
    luaL_setfuncs(L, fns, 0);
}
