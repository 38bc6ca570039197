/*
 * lua_clip.c - the Lua binding of the clip part (registered by rvl_open_clip
 * as rivals.core.clip): clip userdata owning an rv_clip (__gc and __close on
 * one idempotent close), loading, procedural clips and animation out.  Frames
 * are numbered from 1 on the Lua side.  Misuse raises; failing to read or
 * write a file returns nil, message, class.  lua/rivals/clip.lua builds the
 * user-facing module on top.
 */
#include "rvl.h"

#include <stdlib.h>
#include <string.h>

#define CLIP_MT "rivals.clip"

typedef struct lclip {
    rv_clip *c;
} lclip;

/* Pushes an empty clip userdata (made before the core object, so that a
 * memory error in Lua cannot leak what the core builds). */
static lclip *new_ud(lua_State *L, const char *source)
{
    lclip *u = lua_newuserdatauv(L, sizeof *u, 1);
    u->c = NULL;
    lua_pushstring(L, source ? source : "");
    lua_setiuservalue(L, -2, 1);
    luaL_setmetatable(L, CLIP_MT);
    return u;
}

static lclip *check_ud(lua_State *L, int idx)
{
    return luaL_checkudata(L, idx, CLIP_MT);
}

static rv_clip *check_clip(lua_State *L, int idx)
{
    lclip *u = check_ud(L, idx);
    if (!u->c) luaL_error(L, "rivals.clip: the clip is closed");
    return u->c;
}

static int l_close(lua_State *L)
{
    lclip *u = check_ud(L, 1);
    rv_clip_free(u->c);
    u->c = NULL;
    return 0;
}

/* A 1-based frame argument into 0-based, range-checked. */
static int check_frame(lua_State *L, rv_clip *c, int idx, const char *what)
{
    lua_Integer f = luaL_checkinteger(L, idx);
    if (f < 1 || f > rv_clip_frames(c))
        luaL_error(L, "rivals.clip: %s: frame %d is outside 1..%d", what, (int)f,
                   rv_clip_frames(c));
    return (int)f - 1;
}

static const char *source_of(lua_State *L, int idx)
{
    lua_getiuservalue(L, idx, 1);
    const char *s = lua_tostring(L, -1);
    lua_pop(L, 1);
    return s ? s : "";
}

/* -------------------------------------------------------------- options */

/* "x", "+y", "-z" (any case) into axis and sign. */
static void axis_opt(lua_State *L, int idx, const char *key, int *axis, int *sign,
                     const char *where)
{
    const char *s = rvl_opt_string(L, idx, key, NULL, where);
    if (!s) return;
    int sg = 1;
    if (*s == '+' || *s == '-') sg = *s++ == '-' ? -1 : 1;
    int a = (*s == 'x' || *s == 'X')   ? 0
            : (*s == 'y' || *s == 'Y') ? 1
            : (*s == 'z' || *s == 'Z') ? 2
                                       : -1;
    if (a < 0 || s[1] != '\0')
        luaL_error(L, "%s: field '%s' must be an axis such as \"y\", \"+z\" or \"-x\" (got \"%s\")",
                   where, key, lua_tostring(L, -1) ? lua_tostring(L, -1) : s);
    *axis = a, *sign = sg;
}

static void clip_opts(lua_State *L, int idx, rv_clip_opts *o, const char *where)
{
    rv_clip_opts_init(o);
    if (lua_isnoneornil(L, idx)) return;
    luaL_checktype(L, idx, LUA_TTABLE);
    axis_opt(L, idx, "up", &o->up, &o->up_sign, where);
    axis_opt(L, idx, "forward", &o->forward, &o->forward_sign, where);
    o->scale = rvl_opt_number(L, idx, "scale", o->scale, where);
    o->smooth = rvl_opt_number(L, idx, "smooth", o->smooth, where);
    o->smooth_path = rvl_opt_boolean(L, idx, "smooth_path", o->smooth_path, where);
    int t = lua_getfield(L, idx, "tpose");
    if (t == LUA_TBOOLEAN)
        o->tpose = lua_toboolean(L, -1) ? 1 : 0;
    else if (t == LUA_TSTRING && strcmp(lua_tostring(L, -1), "auto") == 0)
        o->tpose = -1;
    else if (t != LUA_TNIL)
        luaL_error(L, "%s: field 'tpose' must be true (skip frame 1), false (keep it) or \"auto\"",
                   where);
    lua_pop(L, 1);
    if (o->up == o->forward)
        luaL_error(L, "%s: fields 'up' and 'forward' must be different axes", where);
    if (!(o->scale > 0)) luaL_error(L, "%s: field 'scale' must be > 0 (got %g)", where, o->scale);
}

/* ------------------------------------------------------------- creating */

static int l_load(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    rv_clip_opts o;
    clip_opts(L, 2, &o, "rivals.clip.load");
    rv_error err;
    lclip *u = new_ud(L, path);
    u->c = rv_clip_load(path, &o, &err);
    if (!u->c) return rvl_fail(L, &err);
    return 1;
}

static int l_parse(lua_State *L)
{
    size_t len;
    const char *text = luaL_checklstring(L, 1, &len);
    const char *name = luaL_optstring(L, 2, "(string)");
    rv_clip_opts o;
    clip_opts(L, 3, &o, "rivals.clip.parse");
    rv_error err;
    lclip *u = new_ud(L, name);
    u->c = rv_clip_parse(text, len, name, &o, &err);
    if (!u->c) return rvl_fail(L, &err);
    return 1;
}

static int l_synth(lua_State *L)
{
    const char *where = "rivals.clip.procedural";
    rv_synth_opts o;
    rv_synth_opts_init(&o);
    if (!lua_isnoneornil(L, 1)) {
        luaL_checktype(L, 1, LUA_TTABLE);
        const char *st = rvl_opt_string(L, 1, "style", "walk", where);
        if (!strcmp(st, "walk"))
            o.style = RV_SYNTH_WALK;
        else if (!strcmp(st, "hop"))
            o.style = RV_SYNTH_HOP;
        else if (!strcmp(st, "march"))
            o.style = RV_SYNTH_MARCH;
        else
            luaL_error(L, "%s: field 'style' must be \"walk\", \"hop\" or \"march\" (got \"%s\")",
                       where, st);
        o.speed = rvl_opt_number(L, 1, "speed", o.speed, where);
        o.step_rate = rvl_opt_number(L, 1, "step_rate", o.step_rate, where);
        o.turn = rvl_opt_number(L, 1, "turn", o.turn, where);
        o.duration = rvl_opt_number(L, 1, "duration", o.duration, where);
        o.fps = rvl_opt_number(L, 1, "fps", o.fps, where);
        o.loop = rvl_opt_boolean(L, 1, "loop", o.loop, where);
    }
    rv_error err;
    lclip *u = new_ud(L, "procedural");
    u->c = rv_clip_synth(&o, &err);
    if (!u->c) return rvl_raise(L, where, &err);
    return 1;
}

/* Segments { { clip =, start = { x =, y =, phi = } }, ... } into seg[]. */
static rv_anim_segment *anim_segments(lua_State *L, int idx, int *n, rv_anim_opts *o, int oidx,
                                      const char *where)
{
    lua_settop(L, oidx); /* the options slot exists even when not given */
    luaL_checktype(L, idx, LUA_TTABLE);
    lua_Integer len = luaL_len(L, idx);
    if (len < 1) luaL_error(L, "%s: needs at least one segment", where);
    if (len > 10000000) luaL_error(L, "%s: too many segments (%d)", where, (int)len);
    rv_anim_segment *seg = lua_newuserdatauv(L, (size_t)len * sizeof *seg, 0); /* freed by GC */
    for (lua_Integer i = 1; i <= len; i++) {
        if (lua_geti(L, idx, i) != LUA_TTABLE)
            luaL_error(L, "%s: segment %d must be a table { clip =, start = { x =, y =, phi = } }",
                       where, (int)i);
        lua_getfield(L, -1, "clip");
        lclip *u = luaL_testudata(L, -1, CLIP_MT);
        if (!u || !u->c)
            luaL_error(L, "%s: segment %d: field 'clip' must be a clip", where, (int)i);
        seg[i - 1].clip = u->c;
        lua_pop(L, 1);
        if (lua_getfield(L, -1, "start") != LUA_TTABLE)
            luaL_error(L, "%s: segment %d: field 'start' must be a table { x =, y =, phi = }",
                       where, (int)i);
        const char *keys[3] = {"x", "y", "phi"};
        double v[3];
        for (int k = 0; k < 3; k++) {
            int t = lua_getfield(L, -1, keys[k]);
            if (t != LUA_TNUMBER && k == 2) { /* theta is accepted for phi */
                lua_pop(L, 1);
                t = lua_getfield(L, -1, "theta");
            }
            int ok;
            v[k] = lua_tonumberx(L, -1, &ok);
            if (!ok)
                luaL_error(L, "%s: segment %d: field 'start.%s' must be a number", where, (int)i,
                           keys[k]);
            lua_pop(L, 1);
        }
        seg[i - 1].start.x = v[0], seg[i - 1].start.y = v[1], seg[i - 1].start.th = v[2];
        lua_pop(L, 2);
    }
    rv_anim_opts_init(o);
    if (!lua_isnoneornil(L, oidx)) {
        luaL_checktype(L, oidx, LUA_TTABLE);
        o->blend = rvl_opt_number(L, oidx, "blend", o->blend, where);
    }
    *n = (int)len;
    return seg;
}

static int l_animation(lua_State *L)
{
    const char *where = "rivals.clip.animation";
    int n;
    rv_anim_opts o;
    rv_anim_segment *seg = anim_segments(L, 1, &n, &o, 2, where);
    int *first = lua_newuserdatauv(L, (size_t)n * sizeof *first, 0);
    rv_error err;
    lclip *u = new_ud(L, "animation");
    u->c = rv_anim_build(seg, n, &o, first, &err);
    if (!u->c) return rvl_raise(L, where, &err);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushinteger(L, first[i] + 1);
        lua_rawseti(L, -2, i + 1);
    }
    return 2;
}

static int l_write_animation(lua_State *L)
{
    const char *where = "rivals.clip.write_animation";
    const char *path = luaL_checkstring(L, 1);
    int n;
    rv_anim_opts o;
    rv_anim_segment *seg = anim_segments(L, 2, &n, &o, 3, where);
    rv_error err;
    rv_clip *c = rv_anim_build(seg, n, &o, NULL, &err);
    if (!c) return rvl_raise(L, where, &err);
    int rc = rv_clip_save(c, path, 6, &err);
    int frames = rv_clip_frames(c);
    rv_clip_free(c);
    if (rc) return rvl_fail(L, &err);
    lua_pushinteger(L, frames);
    return 1;
}

/* -------------------------------------------------------------- methods */

static void push_pose(lua_State *L, rv_pose p)
{
    lua_createtable(L, 0, 3);
    lua_pushnumber(L, p.x);
    lua_setfield(L, -2, "x");
    lua_pushnumber(L, p.y);
    lua_setfield(L, -2, "y");
    lua_pushnumber(L, p.th);
    lua_setfield(L, -2, "phi");
}

static int m_frames(lua_State *L)
{
    lua_pushinteger(L, rv_clip_frames(check_clip(L, 1)));
    return 1;
}

static int m_frame_time(lua_State *L)
{
    lua_pushnumber(L, rv_clip_frame_time(check_clip(L, 1)));
    return 1;
}

static int m_frame_rate(lua_State *L)
{
    lua_pushnumber(L, 1.0 / rv_clip_frame_time(check_clip(L, 1)));
    return 1;
}

static int m_duration(lua_State *L)
{
    lua_pushnumber(L, rv_clip_duration(check_clip(L, 1)));
    return 1;
}

static int m_joint_names(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int n = rv_clip_joints(c);
    lua_createtable(L, n, 0);
    for (int j = 0; j < n; j++) {
        lua_pushstring(L, rv_clip_joint_name(c, j));
        lua_rawseti(L, -2, j + 1);
    }
    return 1;
}

static int m_joints(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int n = rv_clip_joints(c);
    lua_createtable(L, n, 0);
    for (int j = 0; j < n; j++) {
        int first, nch = rv_clip_joint_channels(c, j, &first);
        lua_createtable(L, 0, 4);
        lua_pushstring(L, rv_clip_joint_name(c, j));
        lua_setfield(L, -2, "name");
        lua_pushinteger(L, rv_clip_joint_parent(c, j) + 1); /* 0 = none */
        lua_setfield(L, -2, "parent");
        lua_pushinteger(L, nch);
        lua_setfield(L, -2, "channels");
        lua_pushinteger(L, first + 1);
        lua_setfield(L, -2, "column");
        lua_rawseti(L, -2, j + 1);
    }
    return 1;
}

static int m_channels(lua_State *L)
{
    lua_pushinteger(L, rv_clip_channels(check_clip(L, 1)));
    return 1;
}

static int m_frame(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int f = check_frame(L, c, 2, "frame");
    const double *row = rv_clip_frame(c, f);
    int n = rv_clip_channels(c);
    lua_createtable(L, n, 0);
    for (int k = 0; k < n; k++) {
        lua_pushnumber(L, row[k]);
        lua_rawseti(L, -2, k + 1);
    }
    return 1;
}

static int m_ground(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    rv_pose p = rv_clip_ground(c, check_frame(L, c, 2, "ground"));
    lua_pushnumber(L, p.x);
    lua_pushnumber(L, p.y);
    lua_pushnumber(L, p.th);
    return 3;
}

static int m_root(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    rv_pose p = rv_clip_root_raw(c, check_frame(L, c, 2, "root"));
    lua_pushnumber(L, p.x);
    lua_pushnumber(L, p.y);
    lua_pushnumber(L, p.th);
    return 3;
}

static int m_root_path(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int raw = lua_toboolean(L, 2), n = rv_clip_frames(c);
    lua_createtable(L, n, 0);
    for (int f = 0; f < n; f++) {
        push_pose(L, raw ? rv_clip_root_raw(c, f) : rv_clip_ground(c, f));
        lua_rawseti(L, -2, f + 1);
    }
    return 1;
}

static int m_deltas(lua_State *L)
{
    rv_move m = rv_clip_deltas(check_clip(L, 1));
    lua_pushnumber(L, m.dx);
    lua_pushnumber(L, m.dy);
    lua_pushnumber(L, m.dth);
    return 3;
}

static int m_positions(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int f = check_frame(L, c, 2, "positions"), n = rv_clip_points(c);
    double *xyz = lua_newuserdatauv(L, (size_t)n * 3 * sizeof *xyz, 0);
    rv_error err;
    if (rv_clip_positions(c, f, xyz, &err)) return rvl_raise(L, "rivals.clip: positions", &err);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_createtable(L, 3, 0);
        for (int k = 0; k < 3; k++) {
            lua_pushnumber(L, xyz[3 * i + k]);
            lua_rawseti(L, -2, k + 1);
        }
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

static int m_pose_distance(lua_State *L)
{
    rv_clip *a = check_clip(L, 1);
    int fa = check_frame(L, a, 2, "pose_distance");
    rv_clip *b = check_clip(L, 3);
    int fb = check_frame(L, b, 4, "pose_distance");
    rv_error err;
    double d = rv_clip_pose_distance(a, fa, b, fb, &err);
    if (d < 0) return rvl_raise(L, "rivals.clip: pose_distance", &err);
    lua_pushnumber(L, d);
    return 1;
}

static int m_gait_period(lua_State *L)
{
    rv_error err;
    double p = rv_clip_gait_period(check_clip(L, 1), &err);
    if (p < 0) return rvl_raise(L, "rivals.clip: gait_period", &err);
    lua_pushnumber(L, p);
    return 1;
}

static int m_loop_error(lua_State *L)
{
    rv_error err;
    double d = rv_clip_loop_error(check_clip(L, 1), &err);
    if (d < 0) return rvl_raise(L, "rivals.clip: loop_error", &err);
    lua_pushnumber(L, d);
    return 1;
}

static int m_cut(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int first = check_frame(L, c, 2, "cut"), last = check_frame(L, c, 3, "cut");
    if (last < first)
        luaL_error(L, "rivals.clip: cut: last frame %d is before first frame %d", last + 1,
                   first + 1);
    rv_error err;
    lclip *u = new_ud(L, source_of(L, 1));
    u->c = rv_clip_cut(c, first, last, &err);
    if (!u->c) return rvl_raise(L, "rivals.clip: cut", &err);
    return 1;
}

static int m_retime(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    rv_error err;
    lclip *u = new_ud(L, source_of(L, 1));
    u->c = rv_clip_retime(c, luaL_checknumber(L, 2), &err);
    if (!u->c) return rvl_raise(L, "rivals.clip: retime", &err);
    return 1;
}

static int m_resample(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    double fps = luaL_checknumber(L, 2);
    if (!(fps > 0)) luaL_error(L, "rivals.clip: resample: fps must be > 0 (got %g)", fps);
    rv_error err;
    lclip *u = new_ud(L, source_of(L, 1));
    u->c = rv_clip_resample(c, 1.0 / fps, &err);
    if (!u->c) return rvl_raise(L, "rivals.clip: resample", &err);
    return 1;
}

static int m_turn(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    rv_error err;
    lclip *u = new_ud(L, source_of(L, 1));
    u->c = rv_clip_turn(c, luaL_checknumber(L, 2), &err);
    if (!u->c) return rvl_raise(L, "rivals.clip: turn", &err);
    return 1;
}

static int m_copy(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    rv_error err;
    lclip *u = new_ud(L, source_of(L, 1));
    u->c = rv_clip_copy(c, &err);
    if (!u->c) return rvl_raise(L, "rivals.clip: copy", &err);
    return 1;
}

static int m_cycles(lua_State *L)
{
    const char *where = "rivals.clip.cycles";
    rv_clip *c = check_clip(L, 1);
    rv_cycle_opts o;
    rv_cycle_opts_init(&o);
    lua_Integer max = 10;
    if (!lua_isnoneornil(L, 2)) {
        luaL_checktype(L, 2, LUA_TTABLE);
        o.duration = rvl_opt_number(L, 2, "duration", o.duration, where);
        o.tolerance = rvl_opt_number(L, 2, "tolerance", o.tolerance, where);
        o.min_speed = rvl_opt_number(L, 2, "min_speed", o.min_speed, where);
        o.window = rvl_opt_number(L, 2, "window", o.window, where);
        o.separation = rvl_opt_number(L, 2, "separation", o.separation, where);
        o.first = (int)rvl_opt_integer(L, 2, "first", 1, where) - 1;
        o.last = (int)rvl_opt_integer(L, 2, "last", rv_clip_frames(c), where) - 1;
        max = rvl_opt_integer(L, 2, "max", max, where);
    }
    if (max < 1 || max > 100000) luaL_error(L, "%s: field 'max' must be in 1..100000", where);
    rv_cycle *out = lua_newuserdatauv(L, (size_t)max * sizeof *out, 0);
    int n;
    rv_error err;
    if (rv_clip_cycles(c, &o, out, (int)max, &n, &err)) return rvl_raise(L, where, &err);
    double h = rv_clip_frame_time(c);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_createtable(L, 0, 8);
        lua_pushinteger(L, out[i].first + 1);
        lua_setfield(L, -2, "first");
        lua_pushinteger(L, out[i].last + 1);
        lua_setfield(L, -2, "last");
        lua_pushnumber(L, (out[i].last - out[i].first) * h);
        lua_setfield(L, -2, "duration");
        lua_pushnumber(L, out[i].error);
        lua_setfield(L, -2, "error");
        lua_pushnumber(L, out[i].score);
        lua_setfield(L, -2, "score");
        lua_pushnumber(L, out[i].move.dx);
        lua_setfield(L, -2, "dx");
        lua_pushnumber(L, out[i].move.dy);
        lua_setfield(L, -2, "dy");
        lua_pushnumber(L, out[i].move.dth);
        lua_setfield(L, -2, "dtheta");
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

static int m_save(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    const char *path = luaL_checkstring(L, 2);
    int decimals = -1;
    if (!lua_isnoneornil(L, 3)) {
        luaL_checktype(L, 3, LUA_TTABLE);
        decimals = (int)rvl_opt_integer(L, 3, "decimals", -1, "rivals.clip.save");
    }
    rv_error err;
    if (rv_clip_save(c, path, decimals, &err)) return rvl_fail(L, &err);
    lua_pushboolean(L, 1);
    return 1;
}

static int m_text(lua_State *L)
{
    rv_clip *c = check_clip(L, 1);
    int decimals = (int)luaL_optinteger(L, 2, -1);
    rv_error err;
    size_t len;
    /* the text is owned by a box with __gc, so a raise in pushlstring cannot leak it */
    char **box = lua_newuserdatauv(L, sizeof *box, 0);
    *box = NULL;
    luaL_setmetatable(L, CLIP_MT ".text");
    *box = rv_clip_write(c, decimals, &len, &err);
    if (!*box) return rvl_raise(L, "rivals.clip: text", &err);
    lua_pushlstring(L, *box, len);
    free(*box);
    *box = NULL;
    return 1;
}

static int text_gc(lua_State *L)
{
    char **box = lua_touserdata(L, 1);
    free(*box);
    *box = NULL;
    return 0;
}

static int m_tostring(lua_State *L)
{
    lclip *u = check_ud(L, 1);
    if (!u->c) {
        lua_pushliteral(L, "rivals.clip (closed)");
        return 1;
    }
    lua_pushfstring(L, "rivals.clip '%s' (%d frames at %f fps, %d joints)", source_of(L, 1),
                    rv_clip_frames(u->c), 1.0 / rv_clip_frame_time(u->c), rv_clip_joints(u->c));
    return 1;
}

static int m_tpose(lua_State *L)
{
    lua_pushboolean(L, rv_clip_skipped_tpose(check_clip(L, 1)));
    return 1;
}

static int m_source(lua_State *L)
{
    check_ud(L, 1);
    lua_getiuservalue(L, 1, 1);
    return 1;
}

static const luaL_Reg methods[] = {
    {"frames", m_frames},
    {"joints", m_joints},
    {"frame", m_frame},
    {"ground", m_ground},
    {"root", m_root},
    {"root_path", m_root_path},
    {"deltas", m_deltas},
    {"positions", m_positions},
    {"pose_distance", m_pose_distance},
    {"loop_error", m_loop_error},
    {"gait_period", m_gait_period},
    {"cut", m_cut},
    {"retime", m_retime},
    {"resample", m_resample},
    {"turn", m_turn},
    {"copy", m_copy},
    {"cycles", m_cycles},
    {"save", m_save},
    {"text", m_text},
    {"close", l_close},
    {NULL, NULL},
};

static int m_joint_count(lua_State *L)
{
    lua_pushinteger(L, rv_clip_joints(check_clip(L, 1)));
    return 1;
}

/* Fields read like c.frame_count (computed on access); any other key is a
 * method from the table in upvalue 1. */
static const luaL_Reg fields[] = {
    {"frame_count", m_frames},      {"frame_rate", m_frame_rate},
    {"frame_time", m_frame_time},   {"duration", m_duration},
    {"joint_names", m_joint_names}, {"joint_count", m_joint_count},
    {"channel_count", m_channels},  {"source", m_source},
    {"tpose_skipped", m_tpose},     {NULL, NULL},
};

static int m_index(lua_State *L)
{
    const char *k = luaL_checkstring(L, 2);
    for (const luaL_Reg *f = fields; f->name; f++)
        if (!strcmp(k, f->name)) {
            lua_settop(L, 1);
            return f->func(L);
        }
    lua_pushvalue(L, lua_upvalueindex(1));
    lua_getfield(L, -1, k);
    return 1;
}

static int l_is_clip(lua_State *L)
{
    lclip *u = luaL_testudata(L, 1, CLIP_MT);
    lua_pushboolean(L, u && u->c);
    return 1;
}

void rvl_open_clip(lua_State *L)
{
    if (luaL_newmetatable(L, CLIP_MT)) {
        lua_pushcfunction(L, l_close);
        lua_setfield(L, -2, "__gc");
        lua_pushcfunction(L, l_close);
        lua_setfield(L, -2, "__close");
        lua_pushcfunction(L, m_tostring);
        lua_setfield(L, -2, "__tostring");
        luaL_newlib(L, methods);
        lua_pushcclosure(L, m_index, 1);
        lua_setfield(L, -2, "__index");
        lua_pushliteral(L, "rivals.clip");
        lua_setfield(L, -2, "__name");
    }
    lua_pop(L, 1);
    if (luaL_newmetatable(L, CLIP_MT ".text")) {
        lua_pushcfunction(L, text_gc);
        lua_setfield(L, -2, "__gc");
    }
    lua_pop(L, 1);
    static const luaL_Reg fns[] = {
        {"load", l_load},
        {"parse", l_parse},
        {"procedural", l_synth},
        {"animation", l_animation},
        {"write_animation", l_write_animation},
        {"is_clip", l_is_clip},
        {NULL, NULL},
    };
    luaL_newlib(L, fns);
    lua_setfield(L, -2, "clip");
}
