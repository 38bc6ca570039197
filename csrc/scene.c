/*
 * scene.c - the scene engine of rivals_scene.h (DESIGN §1, "Runtime
 * strategies", "Teams", "Shooting scenes"): action sets, pairings of sets
 * with the policy (trained model) that governs them, characters, the team
 * rule, decision rounds at segment boundaries, and the simulation between
 * them: root motion along each segment, bullets, hits and captures, events
 * and recorded frames.
 *
 * A step has two parts.  The decision round is transactional: every
 * character whose segment ended chooses an opponent and its pair's game is
 * solved (one solve serves both members of a pair that chose each other);
 * only when all of that succeeded are the actions sampled, in character
 * order, from the one seeded generator.  Then all segments play until the
 * earliest one ends, in sub-steps over which every root moves linearly, so
 * that first contacts (bullet-root, chaser-evader) are solved exactly as the
 * roots of a quadratic and applied in time order.
 */
#include "rv_internal.h"
#include "rv_spatial.h"

#include <string.h>

#define T_EPS 1e-9 /* times closer than this are the same instant */
#define MAX_ACTIONS 64

typedef struct sset {
    char *name;
    int n;
    rv_move *moves;
    double duration;
    long *path_off; /* per action: offset into sc->paths, -1 = arc */
    int *path_n;
} sset;

typedef struct spair {
    int a, b;
    rv_scene_policy p;
} spair;

typedef struct schar {
    int team, set;
    rv_scene_status status;
    double stop_time;
    rv_pose start, pose, stop_pose;
    rv_pose seg_pose; /* the current segment: start pose, times, action */
    double seg_t0, seg_t1;
    int action;
    int opponent, switches;
    rv_scene_decision *dec;
    long ndec, capdec;
    double next_fire;
    /* decision-round scratch */
    int deciding, choice, solved;
    rv_pose state;
} schar;

/* a candidate event of a sub-step */
enum { CEV_FIRE = 0, CEV_HIT = 1, CEV_CAUGHT = 2 };
typedef struct cev {
    double time;
    int kind, who, other; /* FIRE: who = shooter; HIT: who = target; CAUGHT: who = evader */
    long bullet;          /* HIT, FIRE: index into the tentative bullets */
} cev;

typedef struct tbullet {
    rv_scene_bullet b;
    long real; /* index in sc->bul once fired, -1 before */
} tbullet;

struct rv_scene {
    rv_scene_opts o;
    rv_rng rng;
    double t;
    int over, started, broken;
    sset *sets;
    int nsets, capsets;
    spair *pairs;
    int npairs, cappairs;
    int *pmap; /* nsets * nsets -> pairing index, -1 = none */
    rv_pose *paths;
    long npaths, cappaths;
    schar *ch;
    int nch, capch;
    double *strat;
    long nstrat, capstrat;
    rv_scene_event *ev;
    long nev, capev;
    rv_scene_bullet *bul;
    long nbul, capbul;
    long *live;
    long nlive, caplive;
    rv_pose *frames;
    long nframes, capframes;
    rv_scene_choose_fn chooser;
    void *chooser_ud;
    rv_scene_stats stats;
    int maxn;
    /* scratch */
    rv_spatial sp[2];
    int *ids, *hits;
    double *xs, *ys;
    rv_scene_candidate *cand;
    double *sol; /* per character: value, x[maxn], y[maxn] */
    rv_pose *pa, *pb;
    cev *cev;
    long ncev, capcev;
    tbullet *tb;
    long ntb, captb;
};

/* Grows *p (an array of elem-byte items with capacity *cap) to hold need. */
static int grow(void *pp, long *cap, long need, size_t elem, rv_error *err)
{
    void **p = pp;
    if (need <= *cap) return RV_OK;
    long nc = *cap < 16 ? 16 : *cap;
    while (nc < need) nc += nc / 2 + 1;
    size_t bytes;
    if (!rv_mul_size((size_t)nc, elem, &bytes))
        return rv_seterr(err, RV_ENOMEM, "scene: array of %ld items is too large", need);
    void *q = realloc(*p, bytes);
    if (!q) return rv_seterr(err, RV_ENOMEM, "scene: out of memory (%zu bytes)", bytes);
    *p = q;
    *cap = nc;
    return RV_OK;
}

void rv_scene_opts_init(rv_scene_opts *o)
{
    memset(o, 0, sizeof *o);
    o->seed = 1;
    o->radius = 10;
    o->capture_radius = 0;
    o->fire_interval = 0;
    o->bullet_speed = 10;
    o->bullet_range = 15;
    o->hit_radius = 0.4;
    o->fps = 30;
    o->substep = 1.0 / 60;
}

static int check_opts(const rv_scene_opts *o, rv_error *err)
{
    if (!(o->radius > 0))
        return rv_seterr(err, RV_EINVAL, "radius must be a number > 0 (got %g)", o->radius);
    if (!(o->capture_radius >= 0) || !isfinite(o->capture_radius))
        return rv_seterr(err, RV_EINVAL, "capture_radius must be a finite number >= 0 (got %g)",
                         o->capture_radius);
    if (!(o->fire_interval >= 0) || !isfinite(o->fire_interval))
        return rv_seterr(err, RV_EINVAL, "fire_interval must be a finite number >= 0 (got %g)",
                         o->fire_interval);
    if (!(o->bullet_speed > 0) || !isfinite(o->bullet_speed))
        return rv_seterr(err, RV_EINVAL, "bullet_speed must be a finite number > 0 (got %g)",
                         o->bullet_speed);
    if (!(o->bullet_range > 0) || !isfinite(o->bullet_range))
        return rv_seterr(err, RV_EINVAL, "bullet_range must be a finite number > 0 (got %g)",
                         o->bullet_range);
    if (!(o->hit_radius > 0) || !isfinite(o->hit_radius))
        return rv_seterr(err, RV_EINVAL, "hit_radius must be a finite number > 0 (got %g)",
                         o->hit_radius);
    if (!(o->fps >= 0) || o->fps > 1000)
        return rv_seterr(err, RV_EINVAL, "fps must be a number in [0, 1000] (got %g)", o->fps);
    if (!(o->substep >= 1e-4) || o->substep > 10)
        return rv_seterr(err, RV_EINVAL, "substep must be a number in [1e-4, 10] (got %g)",
                         o->substep);
    return RV_OK;
}

rv_scene *rv_scene_new(const rv_scene_opts *o, rv_error *err)
{
    rv_scene_opts d;
    if (!o) {
        rv_scene_opts_init(&d);
        o = &d;
    }
    if (check_opts(o, err)) return NULL;
    rv_scene *sc = calloc(1, sizeof *sc);
    if (!sc) {
        rv_seterr(err, RV_ENOMEM, "scene: out of memory");
        return NULL;
    }
    sc->o = *o;
    rv_rng_seed(&sc->rng, o->seed);
    rv_spatial_init(&sc->sp[0]);
    rv_spatial_init(&sc->sp[1]);
    return sc;
}

void rv_scene_free(rv_scene *sc)
{
    if (!sc) return;
    for (int i = 0; i < sc->nsets; i++) {
        free(sc->sets[i].name);
        free(sc->sets[i].moves);
        free(sc->sets[i].path_off);
        free(sc->sets[i].path_n);
    }
    for (int i = 0; i < sc->npairs; i++)
        if (sc->pairs[i].p.free) sc->pairs[i].p.free(sc->pairs[i].p.ud);
    for (int i = 0; i < sc->nch; i++) free(sc->ch[i].dec);
    free(sc->sets);
    free(sc->pairs);
    free(sc->pmap);
    free(sc->paths);
    free(sc->ch);
    free(sc->strat);
    free(sc->ev);
    free(sc->bul);
    free(sc->live);
    free(sc->frames);
    rv_spatial_clear(&sc->sp[0]);
    rv_spatial_clear(&sc->sp[1]);
    free(sc->ids);
    free(sc->hits);
    free(sc->xs);
    free(sc->ys);
    free(sc->cand);
    free(sc->sol);
    free(sc->pa);
    free(sc->pb);
    free(sc->cev);
    free(sc->tb);
    free(sc);
}

static int finite_move(rv_move m)
{
    return isfinite(m.dx) && isfinite(m.dy) && isfinite(m.dth);
}

int rv_scene_add_set(rv_scene *sc, const char *name, int n, const rv_move *moves, double duration,
                     rv_error *err)
{
    if (sc->started)
        return -rv_seterr(err, RV_EINVAL, "scene: sets cannot be added after the first step");
    if (!name || !*name) return -rv_seterr(err, RV_EINVAL, "scene: a set needs a name");
    for (int i = 0; i < sc->nsets; i++)
        if (strcmp(sc->sets[i].name, name) == 0)
            return -rv_seterr(err, RV_EINVAL, "scene: set '%s' is already defined", name);
    if (n < 1 || n > MAX_ACTIONS)
        return -rv_seterr(err, RV_EINVAL, "scene: set '%s' must have 1 to %d actions (got %d)",
                          name, MAX_ACTIONS, n);
    if (!(duration > 0) || !isfinite(duration))
        return -rv_seterr(err, RV_EINVAL,
                          "scene: set '%s' duration must be a finite number > 0 (got %g)", name,
                          duration);
    for (int a = 0; a < n; a++)
        if (!finite_move(moves[a]))
            return -rv_seterr(err, RV_EINVAL, "scene: set '%s' action %d has a non-finite move",
                              name, a + 1);
    long cap = sc->capsets;
    int rc = grow(&sc->sets, &cap, sc->nsets + 1, sizeof *sc->sets, err);
    if (rc) return -rc;
    sc->capsets = (int)cap;
    sset s = {0};
    size_t len = strlen(name);
    s.name = malloc(len + 1);
    s.moves = malloc((size_t)n * sizeof *s.moves);
    s.path_off = malloc((size_t)n * sizeof *s.path_off);
    s.path_n = malloc((size_t)n * sizeof *s.path_n);
    if (!s.name || !s.moves || !s.path_off || !s.path_n) {
        free(s.name), free(s.moves), free(s.path_off), free(s.path_n);
        return -rv_seterr(err, RV_ENOMEM, "scene: out of memory");
    }
    memcpy(s.name, name, len + 1);
    memcpy(s.moves, moves, (size_t)n * sizeof *moves);
    for (int a = 0; a < n; a++) s.path_off[a] = -1, s.path_n[a] = 0;
    s.n = n;
    s.duration = duration;
    sc->sets[sc->nsets] = s;
    if (n > sc->maxn) sc->maxn = n;
    return sc->nsets++;
}

int rv_scene_set_path(rv_scene *sc, int set, int action, int np, const rv_pose *path, rv_error *err)
{
    if (set < 0 || set >= sc->nsets) return rv_seterr(err, RV_EINVAL, "scene: no set %d", set);
    sset *s = &sc->sets[set];
    if (action < 0 || action >= s->n)
        return rv_seterr(err, RV_EINVAL, "scene: set '%s' has no action %d", s->name, action + 1);
    if (np < 2)
        return rv_seterr(err, RV_EINVAL, "scene: a root path needs at least 2 poses (got %d)", np);
    for (int k = 0; k < np; k++)
        if (!isfinite(path[k].x) || !isfinite(path[k].y) || !isfinite(path[k].th))
            return rv_seterr(err, RV_EINVAL, "scene: root path pose %d is not finite", k + 1);
    int rc = grow(&sc->paths, &sc->cappaths, sc->npaths + np, sizeof *sc->paths, err);
    if (rc) return rc;
    memcpy(sc->paths + sc->npaths, path, (size_t)np * sizeof *path);
    s->path_off[action] = sc->npaths;
    s->path_n[action] = np;
    sc->npaths += np;
    return RV_OK;
}

int rv_scene_add_pairing(rv_scene *sc, int set_a, int set_b, const rv_scene_policy *p,
                         rv_error *err)
{
    int rc = RV_OK;
    if (sc->started)
        rc = rv_seterr(err, RV_EINVAL, "scene: pairings cannot be added after the first step");
    else if (set_a < 0 || set_a >= sc->nsets || set_b < 0 || set_b >= sc->nsets)
        rc = rv_seterr(err, RV_EINVAL, "scene: pairing of unknown sets %d and %d", set_a, set_b);
    else if (!p->value || !p->strategy)
        rc = rv_seterr(err, RV_EINVAL, "scene: a policy needs value and strategy functions");
    else if (p->na != sc->sets[set_a].n || p->nb != sc->sets[set_b].n)
        rc = rv_seterr(err, RV_EINVAL,
                       "scene: the policy for %s vs %s has %d x %d actions, the sets %d x %d",
                       sc->sets[set_a].name, sc->sets[set_b].name, p->na, p->nb, sc->sets[set_a].n,
                       sc->sets[set_b].n);
    for (int i = 0; rc == RV_OK && i < sc->npairs; i++)
        if (sc->pairs[i].a == set_a && sc->pairs[i].b == set_b)
            rc = rv_seterr(err, RV_EINVAL, "scene: pairing %s vs %s is already defined",
                           sc->sets[set_a].name, sc->sets[set_b].name);
    if (rc == RV_OK) {
        long cap = sc->cappairs;
        rc = grow(&sc->pairs, &cap, sc->npairs + 1, sizeof *sc->pairs, err);
        sc->cappairs = (int)cap;
    }
    if (rc) {
        if (p->free) p->free(p->ud);
        return rc;
    }
    spair *q = &sc->pairs[sc->npairs++];
    q->a = set_a, q->b = set_b, q->p = *p;
    return RV_OK;
}

int rv_scene_add_character(rv_scene *sc, int team, int set, rv_pose w, rv_error *err)
{
    if (sc->started)
        return -rv_seterr(err, RV_EINVAL, "scene: characters cannot be added after the first step");
    if (team != RV_TEAM_A && team != RV_TEAM_B)
        return -rv_seterr(err, RV_EINVAL, "scene: team must be RV_TEAM_A or RV_TEAM_B (got %d)",
                          team);
    if (set < 0 || set >= sc->nsets) return -rv_seterr(err, RV_EINVAL, "scene: no set %d", set);
    if (!isfinite(w.x) || !isfinite(w.y) || !isfinite(w.th))
        return -rv_seterr(err, RV_EINVAL, "scene: a character's pose must be finite");
    long cap = sc->capch;
    int rc = grow(&sc->ch, &cap, sc->nch + 1, sizeof *sc->ch, err);
    if (rc) return -rc;
    sc->capch = (int)cap;
    schar *c = &sc->ch[sc->nch];
    memset(c, 0, sizeof *c);
    c->team = team, c->set = set, c->status = RV_ACTIVE;
    w.th = rv_wrap_pi(w.th);
    c->start = c->pose = c->seg_pose = w;
    c->action = -1, c->opponent = -1;
    c->next_fire = sc->o.fire_interval;
    return sc->nch++;
}

void rv_scene_set_chooser(rv_scene *sc, rv_scene_choose_fn fn, void *ud)
{
    sc->chooser = fn;
    sc->chooser_ud = ud;
}

/* ------------------------------------------------------------ motion */

rv_pose rv_move_arc(rv_move m, double u)
{
    if (u <= 0) return (rv_pose){0, 0, 0};
    if (u >= 1) return (rv_pose){m.dx, m.dy, m.dth};
    double len = hypot(m.dx, m.dy), s = m.dx < 0 ? -len : len;
    double u2 = u * u, u3 = u2 * u;
    double h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    rv_pose p = {h10 * s + h01 * m.dx + h11 * s * cos(m.dth), h01 * m.dy + h11 * s * sin(m.dth),
                 m.dth * u};
    return p;
}

static rv_pose local_pose(const rv_scene *sc, const sset *s, int a, double u)
{
    if (s->path_off[a] < 0) return rv_move_arc(s->moves[a], u);
    const rv_pose *p = sc->paths + s->path_off[a];
    int np = s->path_n[a];
    if (u <= 0) return p[0];
    if (u >= 1) return p[np - 1];
    double f = u * (np - 1);
    int k = (int)f;
    if (k >= np - 1) k = np - 2;
    double w = f - k;
    rv_pose r = {p[k].x + w * (p[k + 1].x - p[k].x), p[k].y + w * (p[k + 1].y - p[k].y),
                 p[k].th + w * rv_wrap_pi(p[k + 1].th - p[k].th)};
    return r;
}

/* World pose of an active character at time tau within its segment. */
static rv_pose seg_pose_at(const rv_scene *sc, const schar *c, double tau)
{
    if (c->action < 0) return c->pose;
    const sset *s = &sc->sets[c->set];
    double u = (tau - c->seg_t0) / s->duration;
    if (u >= 1 - T_EPS / s->duration) return rv_pose_compose(c->seg_pose, s->moves[c->action]);
    rv_pose l = local_pose(sc, s, c->action, u);
    return rv_pose_compose(c->seg_pose, (rv_move){l.x, l.y, l.th});
}

static rv_pose pose_at(const rv_scene *sc, const schar *c, double tau)
{
    if (c->status != RV_ACTIVE && tau >= c->stop_time) return c->stop_pose;
    return seg_pose_at(sc, c, tau);
}

/* ------------------------------------------------------------ decisions */

static int team_active(const rv_scene *sc, int team)
{
    for (int i = 0; i < sc->nch; i++)
        if (sc->ch[i].team == team && sc->ch[i].status == RV_ACTIVE) return 1;
    return 0;
}

static int start(rv_scene *sc, rv_error *err)
{
    int na = 0, nb = 0;
    for (int i = 0; i < sc->nch; i++) *(sc->ch[i].team == RV_TEAM_A ? &na : &nb) += 1;
    if (na == 0 || nb == 0)
        return rv_seterr(err, RV_EINVAL,
                         "scene: both teams need at least one character (A: %d, "
                         "B: %d)",
                         na, nb);
    size_t ns = (size_t)sc->nsets;
    sc->pmap = malloc(ns * ns * sizeof *sc->pmap);
    if (!sc->pmap) return rv_seterr(err, RV_ENOMEM, "scene: out of memory");
    for (size_t k = 0; k < ns * ns; k++) sc->pmap[k] = -1;
    for (int p = 0; p < sc->npairs; p++) sc->pmap[sc->pairs[p].a * sc->nsets + sc->pairs[p].b] = p;
    for (int i = 0; i < sc->nch; i++) {
        if (sc->ch[i].team != RV_TEAM_A) continue;
        for (int j = 0; j < sc->nch; j++) {
            if (sc->ch[j].team != RV_TEAM_B) continue;
            int a = sc->ch[i].set, b = sc->ch[j].set;
            if (sc->pmap[a * sc->nsets + b] < 0) {
                free(sc->pmap);
                sc->pmap = NULL;
                return rv_seterr(err, RV_EINVAL,
                                 "scene: no model for team A's set '%s' against team B's set "
                                 "'%s' (characters %d and %d)",
                                 sc->sets[a].name, sc->sets[b].name, i + 1, j + 1);
            }
        }
    }
    size_t n = (size_t)sc->nch, w = 1 + 2 * (size_t)sc->maxn;
    sc->ids = malloc(n * sizeof *sc->ids);
    sc->hits = malloc(n * sizeof *sc->hits);
    sc->xs = malloc(n * sizeof *sc->xs);
    sc->ys = malloc(n * sizeof *sc->ys);
    sc->cand = malloc(n * sizeof *sc->cand);
    sc->sol = malloc(n * w * sizeof *sc->sol);
    sc->pa = malloc(n * sizeof *sc->pa);
    sc->pb = malloc(n * sizeof *sc->pb);
    if (!sc->ids || !sc->hits || !sc->xs || !sc->ys || !sc->cand || !sc->sol || !sc->pa ||
        !sc->pb) {
        free(sc->pmap);
        sc->pmap = NULL;
        return rv_seterr(err, RV_ENOMEM, "scene: out of memory for %d characters", sc->nch);
    }
    sc->started = 1;
    return RV_OK;
}

/* Indexes the active members of a team at positions p (or their poses). */
static int index_team(rv_scene *sc, int team, const rv_pose *p, double h, rv_error *err)
{
    int m = 0;
    for (int i = 0; i < sc->nch; i++) {
        const schar *c = &sc->ch[i];
        if (c->team != team || c->status != RV_ACTIVE) continue;
        rv_pose q = p ? p[i] : c->pose;
        sc->ids[m] = i, sc->xs[m] = q.x, sc->ys[m] = q.y;
        m++;
    }
    return rv_spatial_build(&sc->sp[team], m, sc->ids, sc->xs, sc->ys, h, err);
}

static const rv_scene_policy *pair_policy(const rv_scene *sc, int ia, int ib)
{
    return &sc->pairs[sc->pmap[sc->ch[ia].set * sc->nsets + sc->ch[ib].set]].p;
}

/* Orders candidates best first: team A by V descending, team B ascending,
 * then nearer, then lower index.  NaN values come last. */
static int better(const rv_scene_candidate *p, const rv_scene_candidate *q, int team)
{
    int pn = isnan(p->value), qn = isnan(q->value);
    if (pn != qn) return qn;
    if (!pn && p->value != q->value)
        return team == RV_TEAM_A ? p->value > q->value : p->value < q->value;
    if (p->distance != q->distance) return p->distance < q->distance;
    return p->id < q->id;
}

static int choose(rv_scene *sc, int i, rv_error *err)
{
    schar *c = &sc->ch[i];
    int other = 1 - c->team, m;
    if (isfinite(sc->o.radius)) {
        m = rv_spatial_within(&sc->sp[other], c->pose.x, c->pose.y, sc->o.radius, sc->hits);
    } else {
        m = 0;
        for (int j = 0; j < sc->nch; j++)
            if (sc->ch[j].team == other && sc->ch[j].status == RV_ACTIVE) sc->hits[m++] = j;
    }
    if (m == 0) {
        int j = rv_spatial_nearest(&sc->sp[other], c->pose.x, c->pose.y, NULL);
        if (j < 0) return rv_seterr(err, RV_EINVAL, "scene: character %d has no opponent", i + 1);
        sc->hits[m++] = j;
    }
    for (int k = 0; k < m; k++) {
        int j = sc->hits[k], ia = c->team == RV_TEAM_A ? i : j, ib = ia == i ? j : i;
        rv_scene_candidate *q = &sc->cand[k];
        const rv_scene_policy *p = pair_policy(sc, ia, ib);
        q->id = j;
        q->state = rv_pair_state(sc->ch[ia].pose, sc->ch[ib].pose);
        q->value = p->value(p->ud, q->state);
        q->distance = hypot(sc->ch[j].pose.x - c->pose.x, sc->ch[j].pose.y - c->pose.y);
    }
    for (int a = 1; a < m; a++) { /* insertion sort: few candidates */
        rv_scene_candidate v = sc->cand[a];
        int b = a - 1;
        while (b >= 0 && better(&v, &sc->cand[b], c->team)) sc->cand[b + 1] = sc->cand[b], b--;
        sc->cand[b + 1] = v;
    }
    int pick = sc->cand[0].id;
    rv_pose state = sc->cand[0].state;
    if (sc->chooser) {
        int want = -1;
        int rc = sc->chooser(sc->chooser_ud, sc, i, sc->cand, m, &want, err);
        if (rc) return rc;
        if (want != -1) {
            if (want < 0 || want >= sc->nch || sc->ch[want].team != other ||
                sc->ch[want].status != RV_ACTIVE)
                return rv_seterr(err, RV_ECALLBACK,
                                 "choose_opponent for character %d returned %d, which is not an "
                                 "active opponent",
                                 i + 1, want + 1);
            pick = want;
            int ia = c->team == RV_TEAM_A ? i : want, ib = ia == i ? want : i;
            state = rv_pair_state(sc->ch[ia].pose, sc->ch[ib].pose);
        }
    }
    c->choice = pick;
    c->state = state;
    return RV_OK;
}

static int decide(rv_scene *sc, rv_error *err)
{
    int rc, ndec = 0;
    long nprob = 0;
    for (int i = 0; i < sc->nch; i++) {
        schar *c = &sc->ch[i];
        c->deciding = c->status == RV_ACTIVE && (c->action < 0 || c->seg_t1 <= sc->t + T_EPS);
        c->solved = 0;
        if (c->deciding) ndec++, nprob += sc->sets[c->set].n;
    }
    if (ndec == 0) return RV_OK;
    double h = isfinite(sc->o.radius) ? sc->o.radius : 10;
    if ((rc = index_team(sc, RV_TEAM_A, NULL, h, err))) return rc;
    if ((rc = index_team(sc, RV_TEAM_B, NULL, h, err))) return rc;
    for (int i = 0; i < sc->nch; i++)
        if (sc->ch[i].deciding && (rc = choose(sc, i, err))) return rc;

    /* one solve per pair; a pair that chose each other shares it */
    size_t w = 1 + 2 * (size_t)sc->maxn;
    for (int i = 0; i < sc->nch; i++) {
        schar *c = &sc->ch[i];
        if (!c->deciding) continue;
        int j = c->choice, ia = c->team == RV_TEAM_A ? i : j, ib = ia == i ? j : i;
        double *s = sc->sol + (size_t)i * w;
        const schar *o = &sc->ch[j];
        if (o->deciding && o->solved && o->choice == i) {
            memcpy(s, sc->sol + (size_t)j * w, w * sizeof *s);
        } else {
            const rv_scene_policy *p = pair_policy(sc, ia, ib);
            rc = p->strategy(p->ud, c->state, &s[0], s + 1, s + 1 + sc->maxn, err);
            if (rc) return rc;
            sc->stats.solves++;
        }
        c->solved = 1;
    }

    /* commit: reserve first so that nothing below can fail */
    if ((rc = grow(&sc->strat, &sc->capstrat, sc->nstrat + nprob, sizeof *sc->strat, err)))
        return rc;
    for (int i = 0; i < sc->nch; i++) {
        schar *c = &sc->ch[i];
        if (c->deciding && (rc = grow(&c->dec, &c->capdec, c->ndec + 1, sizeof *c->dec, err)))
            return rc;
    }
    for (int i = 0; i < sc->nch; i++) {
        schar *c = &sc->ch[i];
        if (!c->deciding) continue;
        const sset *set = &sc->sets[c->set];
        const double *s = sc->sol + (size_t)i * w;
        const double *mine = c->team == RV_TEAM_A ? s + 1 : s + 1 + sc->maxn;
        int a = rv_rng_pick(&sc->rng, mine, set->n);
        rv_scene_decision *d = &c->dec[c->ndec++];
        memset(d, 0, sizeof *d); /* padding too: scenes compare bit for bit */
        d->time = sc->t;
        d->pose = c->pose;
        d->opponent = c->choice;
        d->state = c->state;
        d->value = s[0];
        d->action = a;
        d->strategy = sc->nstrat;
        memcpy(sc->strat + sc->nstrat, mine, (size_t)set->n * sizeof *mine);
        sc->nstrat += set->n;
        if (c->opponent >= 0 && c->opponent != c->choice) c->switches++;
        c->opponent = c->choice;
        c->seg_pose = c->pose;
        c->seg_t0 = sc->t;
        c->seg_t1 = sc->t + set->duration;
        c->action = a;
        sc->stats.decisions++;
    }
    sc->stats.rounds++;
    return RV_OK;
}

/* ------------------------------------------------------------ simulation */

/* First s in [0, 1] with |d0 + s (d1 - d0)| <= r, or -1. */
static double first_contact(double x0, double y0, double x1, double y1, double r)
{
    double c = x0 * x0 + y0 * y0 - r * r;
    if (c <= 0) return 0;
    double ex = x1 - x0, ey = y1 - y0, a = ex * ex + ey * ey, b = 2 * (x0 * ex + y0 * ey);
    if (a <= 0 || b >= 0) return -1;
    double disc = b * b - 4 * a * c;
    if (disc < 0) return -1;
    double s = (-b - sqrt(disc)) / (2 * a);
    if (s > 1) return -1;
    return s < 0 ? 0 : s;
}

static int add_cev(rv_scene *sc, double time, int kind, int who, int other, long bullet,
                   rv_error *err)
{
    int rc = grow(&sc->cev, &sc->capcev, sc->ncev + 1, sizeof *sc->cev, err);
    if (rc) return rc;
    sc->cev[sc->ncev++] = (cev){time, kind, who, other, bullet};
    return RV_OK;
}

static int cmp_cev(const void *pa, const void *pb)
{
    const cev *a = pa, *b = pb;
    if (a->time != b->time) return a->time < b->time ? -1 : 1;
    if (a->kind != b->kind) return a->kind - b->kind;
    if (a->who != b->who) return a->who - b->who;
    if (a->other != b->other) return a->other - b->other;
    return (a->bullet > b->bullet) - (a->bullet < b->bullet);
}

static int add_event(rv_scene *sc, rv_scene_event e, rv_error *err)
{
    int rc = grow(&sc->ev, &sc->capev, sc->nev + 1, sizeof *sc->ev, err);
    if (rc) return rc;
    sc->ev[sc->nev++] = e;
    return RV_OK;
}

static void stop(rv_scene *sc, int i, rv_scene_status st, double tau)
{
    schar *c = &sc->ch[i];
    c->stop_pose = seg_pose_at(sc, c, tau);
    c->status = st;
    c->stop_time = tau;
}

/* Hits of tentative bullet k on team `team` over the sub-step [ta, tb]. */
static int bullet_hits(rv_scene *sc, long k, double ta, double tb, double maxmove, rv_error *err)
{
    const rv_scene_bullet *b = &sc->tb[k].b;
    double t1 = b->t0 + sc->o.bullet_range / sc->o.bullet_speed;
    double u0 = b->t0 > ta ? b->t0 : ta, u1 = t1 < tb ? t1 : tb;
    if (!(u1 >= u0)) return RV_OK;
    double cx = cos(b->phi) * sc->o.bullet_speed, cy = sin(b->phi) * sc->o.bullet_speed;
    double bx0 = b->x0 + cx * (u0 - b->t0), by0 = b->y0 + cy * (u0 - b->t0);
    double bx1 = b->x0 + cx * (u1 - b->t0), by1 = b->y0 + cy * (u1 - b->t0);
    double mx = 0.5 * (bx0 + bx1), my = 0.5 * (by0 + by1);
    double reach = 0.5 * hypot(bx1 - bx0, by1 - by0) + sc->o.hit_radius + maxmove;
    int team = 1 - sc->ch[b->shooter].team;
    int m = rv_spatial_within(&sc->sp[team], mx, my, reach, sc->hits);
    double span = tb - ta;
    for (int q = 0; q < m; q++) {
        int j = sc->hits[q];
        double f0 = span > 0 ? (u0 - ta) / span : 0, f1 = span > 0 ? (u1 - ta) / span : 0;
        rv_pose A = sc->pa[j], B = sc->pb[j];
        double jx0 = A.x + f0 * (B.x - A.x), jy0 = A.y + f0 * (B.y - A.y);
        double jx1 = A.x + f1 * (B.x - A.x), jy1 = A.y + f1 * (B.y - A.y);
        double s = first_contact(jx0 - bx0, jy0 - by0, jx1 - bx1, jy1 - by1, sc->o.hit_radius);
        if (s < 0) continue;
        int rc = add_cev(sc, u0 + s * (u1 - u0), CEV_HIT, j, b->shooter, k, err);
        if (rc) return rc;
    }
    return RV_OK;
}

/* One sub-step [ta, tb]; sets *t_over when a team goes down. */
static int substep(rv_scene *sc, double ta, double tb, double *t_over, rv_error *err)
{
    int rc;
    double maxmove = 0;
    for (int i = 0; i < sc->nch; i++) {
        const schar *c = &sc->ch[i];
        if (c->status != RV_ACTIVE) continue;
        sc->pa[i] = seg_pose_at(sc, c, ta);
        sc->pb[i] = seg_pose_at(sc, c, tb);
        double d = hypot(sc->pb[i].x - sc->pa[i].x, sc->pb[i].y - sc->pa[i].y);
        if (d > maxmove) maxmove = d;
    }
    double R = sc->o.capture_radius, hr = sc->o.hit_radius;
    double h = R + 2 * maxmove;
    if (sc->o.fire_interval > 0) {
        double hb = hr + 0.5 * sc->o.bullet_speed * (tb - ta) + maxmove;
        if (hb > h) h = hb;
    }
    if (h < 0.5) h = 0.5;
    if ((rc = index_team(sc, RV_TEAM_A, sc->pa, h, err))) return rc;
    if ((rc = index_team(sc, RV_TEAM_B, sc->pa, h, err))) return rc;
    sc->ncev = 0;
    sc->ntb = 0;

    if (R > 0) {
        for (int j = 0; j < sc->nch; j++) {
            const schar *c = &sc->ch[j];
            if (c->team != RV_TEAM_B || c->status != RV_ACTIVE) continue;
            int m = rv_spatial_within(&sc->sp[RV_TEAM_A], sc->pa[j].x, sc->pa[j].y, R + 2 * maxmove,
                                      sc->hits);
            for (int q = 0; q < m; q++) {
                int i = sc->hits[q];
                double s = first_contact(sc->pa[j].x - sc->pa[i].x, sc->pa[j].y - sc->pa[i].y,
                                         sc->pb[j].x - sc->pb[i].x, sc->pb[j].y - sc->pb[i].y, R);
                if (s >= 0 && (rc = add_cev(sc, ta + s * (tb - ta), CEV_CAUGHT, j, i, -1, err)))
                    return rc;
            }
        }
    }
    if (sc->o.fire_interval > 0) {
        /* bullets in flight, then the ones fired during the sub-step */
        for (long q = 0; q < sc->nlive; q++) {
            if ((rc = grow(&sc->tb, &sc->captb, sc->ntb + 1, sizeof *sc->tb, err))) return rc;
            sc->tb[sc->ntb] = (tbullet){sc->bul[sc->live[q]], sc->live[q]};
            sc->ntb++;
        }
        for (int i = 0; i < sc->nch; i++) {
            schar *c = &sc->ch[i];
            if (c->status != RV_ACTIVE) continue;
            while (c->next_fire <= tb + T_EPS) {
                double tf = c->next_fire;
                c->next_fire += sc->o.fire_interval;
                rv_pose p = seg_pose_at(sc, c, tf);
                if ((rc = grow(&sc->tb, &sc->captb, sc->ntb + 1, sizeof *sc->tb, err))) return rc;
                sc->tb[sc->ntb] = (tbullet){{i, -1, tf, tf, p.x, p.y, p.th}, -1};
                if ((rc = add_cev(sc, tf, CEV_FIRE, i, -1, sc->ntb, err))) return rc;
                sc->ntb++;
            }
        }
        for (long k = 0; k < sc->ntb; k++)
            if ((rc = bullet_hits(sc, k, ta, tb, maxmove, err))) return rc;
    }
    if (sc->ncev > 1) qsort(sc->cev, (size_t)sc->ncev, sizeof *sc->cev, cmp_cev);

    /* events at the very instant a team goes down still happen (a draw) */
    for (long e = 0; e < sc->ncev && (*t_over < 0 || sc->cev[e].time <= *t_over); e++) {
        const cev *v = &sc->cev[e];
        if (v->kind == CEV_FIRE) {
            tbullet *tbl = &sc->tb[v->bullet];
            if (sc->ch[v->who].status != RV_ACTIVE) continue;
            if ((rc = grow(&sc->bul, &sc->capbul, sc->nbul + 1, sizeof *sc->bul, err)) ||
                (rc = grow(&sc->live, &sc->caplive, sc->nlive + 1, sizeof *sc->live, err)))
                return rc;
            tbl->b.t1 = tbl->b.t0 + sc->o.bullet_range / sc->o.bullet_speed;
            tbl->real = sc->nbul;
            sc->bul[sc->nbul] = tbl->b;
            sc->live[sc->nlive++] = sc->nbul;
            rc = add_event(sc,
                           (rv_scene_event){RV_EVENT_FIRED, v->time, v->who, -1, sc->nbul,
                                            tbl->b.x0, tbl->b.y0},
                           err);
            sc->nbul++;
            if (rc) return rc;
        } else if (v->kind == CEV_HIT) {
            tbullet *tbl = &sc->tb[v->bullet];
            if (tbl->real < 0) continue;
            rv_scene_bullet *b = &sc->bul[tbl->real];
            if (b->target >= 0 || sc->ch[v->who].status != RV_ACTIVE) continue;
            b->target = v->who;
            b->t1 = v->time;
            stop(sc, v->who, RV_HIT, v->time);
            rv_pose p = sc->ch[v->who].stop_pose;
            if ((rc = add_event(
                     sc,
                     (rv_scene_event){RV_EVENT_HIT, v->time, v->who, v->other, tbl->real, p.x, p.y},
                     err)))
                return rc;
        } else {
            if (sc->ch[v->who].status != RV_ACTIVE || sc->ch[v->other].status != RV_ACTIVE)
                continue;
            stop(sc, v->who, RV_CAUGHT, v->time);
            rv_pose p = sc->ch[v->who].stop_pose;
            if ((rc = add_event(
                     sc, (rv_scene_event){RV_EVENT_CAUGHT, v->time, v->who, v->other, -1, p.x, p.y},
                     err)))
                return rc;
        }
        if (v->kind != CEV_FIRE && *t_over < 0 && !team_active(sc, sc->ch[v->who].team))
            *t_over = v->time;
    }
    /* bullets that hit or flew their range leave the live list */
    long keep = 0;
    double end = *t_over >= 0 ? *t_over : tb;
    for (long q = 0; q < sc->nlive; q++) {
        const rv_scene_bullet *b = &sc->bul[sc->live[q]];
        if (b->target < 0 && b->t1 > end + T_EPS) sc->live[keep++] = sc->live[q];
    }
    sc->nlive = keep;
    return RV_OK;
}

static int record_frames(rv_scene *sc, double t_end, rv_error *err)
{
    if (!(sc->o.fps > 0)) return RV_OK;
    long k = sc->nframes;
    while ((double)k / sc->o.fps <= t_end + T_EPS) k++;
    if (k == sc->nframes) return RV_OK;
    long need;
    if (__builtin_mul_overflow(k, (long)sc->nch, &need))
        return rv_seterr(err, RV_ENOMEM, "scene: too many frames");
    int rc = grow(&sc->frames, &sc->capframes, need, sizeof *sc->frames, err);
    if (rc) return rc;
    for (long f = sc->nframes; f < k; f++) {
        double tau = (double)f / sc->o.fps;
        for (int i = 0; i < sc->nch; i++)
            sc->frames[f * sc->nch + i] = pose_at(sc, &sc->ch[i], tau);
    }
    sc->nframes = k;
    return RV_OK;
}

static int advance(rv_scene *sc, rv_error *err)
{
    double t0 = sc->t, t1 = INFINITY, t_over = -1;
    for (int i = 0; i < sc->nch; i++)
        if (sc->ch[i].status == RV_ACTIVE && sc->ch[i].seg_t1 < t1) t1 = sc->ch[i].seg_t1;
    int rc;
    if (sc->o.capture_radius > 0 || sc->o.fire_interval > 0) {
        double n = ceil((t1 - t0) / sc->o.substep - 1e-9);
        long ns = n < 1 ? 1 : (long)n;
        for (long k = 0; k < ns && t_over < 0; k++) {
            double ta = t0 + (t1 - t0) * (double)k / (double)ns;
            double tb = k + 1 == ns ? t1 : t0 + (t1 - t0) * (double)(k + 1) / (double)ns;
            if ((rc = substep(sc, ta, tb, &t_over, err))) return rc;
        }
    }
    double tn = t_over >= 0 ? t_over : t1;
    for (int i = 0; i < sc->nch; i++) {
        schar *c = &sc->ch[i];
        if (c->status == RV_ACTIVE)
            c->pose = seg_pose_at(sc, c, tn);
        else
            c->pose = c->stop_pose;
    }
    if ((rc = record_frames(sc, tn, err))) return rc;
    sc->t = tn;
    if (t_over >= 0 || !team_active(sc, RV_TEAM_A) || !team_active(sc, RV_TEAM_B)) {
        sc->over = 1;
        /* bullets still flying end with the scene */
        for (long q = 0; q < sc->nlive; q++)
            if (sc->bul[sc->live[q]].t1 > tn) sc->bul[sc->live[q]].t1 = tn;
        sc->nlive = 0;
    }
    return RV_OK;
}

int rv_scene_step(rv_scene *sc, rv_error *err)
{
    int rc;
    if (sc->broken) return rv_seterr(err, RV_ENOMEM, "scene: unusable after running out of memory");
    if (!sc->started && (rc = start(sc, err))) return rc;
    if (sc->over) return RV_OK;
    double c0 = rv_now();
    rc = decide(sc, err);
    double c1 = rv_now();
    sc->stats.decision_seconds += c1 - c0;
    if (rc) return rc;
    rc = advance(sc, err);
    sc->stats.sim_seconds += rv_now() - c1;
    if (rc) sc->broken = 1; /* only allocation fails here, mid-way */
    return rc;
}

int rv_scene_run_until(rv_scene *sc, double t_end, rv_error *err)
{
    if (isnan(t_end)) return rv_seterr(err, RV_EINVAL, "scene: run time is not a number");
    while (!sc->over && sc->t < t_end - T_EPS) {
        int rc = rv_scene_step(sc, err);
        if (rc) return rc;
    }
    return RV_OK;
}

/* ------------------------------------------------------------ access */

double rv_scene_time(const rv_scene *sc)
{
    return sc->t;
}
int rv_scene_over(const rv_scene *sc)
{
    return sc->over;
}
int rv_scene_count(const rv_scene *sc)
{
    return sc->nch;
}
int rv_scene_sets(const rv_scene *sc)
{
    return sc->nsets;
}
const rv_scene_opts *rv_scene_get_opts(const rv_scene *sc)
{
    return &sc->o;
}
const rv_scene_stats *rv_scene_get_stats(const rv_scene *sc)
{
    return &sc->stats;
}

const char *rv_scene_set_name(const rv_scene *sc, int set)
{
    return set >= 0 && set < sc->nsets ? sc->sets[set].name : NULL;
}

int rv_scene_set_size(const rv_scene *sc, int set)
{
    return set >= 0 && set < sc->nsets ? sc->sets[set].n : 0;
}

rv_move rv_scene_set_move(const rv_scene *sc, int set, int action)
{
    rv_move z = {0, 0, 0};
    if (set < 0 || set >= sc->nsets || action < 0 || action >= sc->sets[set].n) return z;
    return sc->sets[set].moves[action];
}

double rv_scene_set_duration(const rv_scene *sc, int set)
{
    return set >= 0 && set < sc->nsets ? sc->sets[set].duration : 0;
}

int rv_scene_character(const rv_scene *sc, int i, rv_scene_char *out)
{
    if (i < 0 || i >= sc->nch) return 0;
    const schar *c = &sc->ch[i];
    out->team = c->team;
    out->set = c->set;
    out->status = c->status;
    out->stop_time = c->stop_time;
    out->start = c->start;
    out->pose = c->pose;
    out->opponent = c->opponent;
    out->switches = c->switches;
    out->ndecisions = c->ndec;
    return 1;
}

const rv_scene_decision *rv_scene_decisions(const rv_scene *sc, int i, long *n)
{
    if (i < 0 || i >= sc->nch) {
        *n = 0;
        return NULL;
    }
    *n = sc->ch[i].ndec;
    return sc->ch[i].dec;
}

const double *rv_scene_strategies(const rv_scene *sc)
{
    return sc->strat;
}

const rv_scene_event *rv_scene_events(const rv_scene *sc, long *n)
{
    *n = sc->nev;
    return sc->ev;
}

const rv_scene_bullet *rv_scene_bullets(const rv_scene *sc, long *n)
{
    *n = sc->nbul;
    return sc->bul;
}

const rv_pose *rv_scene_frames(const rv_scene *sc, long *nframes)
{
    *nframes = sc->nframes;
    return sc->frames;
}
