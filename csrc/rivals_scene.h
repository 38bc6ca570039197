/*
 * rivals_scene.h - scenes: characters with world poses and action sets, two
 * teams, the team rule, shooting and capture, driven by trained models
 * (DESIGN §1, "Runtime strategies", "Teams", "Shooting scenes").  Also the
 * smooth root arc of a number-only action and a small PNG writer used for
 * value-function pictures.  Included by rivals.h; do not include it directly.
 *
 * A scene is built in three parts: action sets (rv_scene_add_set), the
 * pairings of sets that say which game governs a team-A member of set T
 * facing a team-B member of set S (rv_scene_add_model, or any policy through
 * rv_scene_add_pairing), and characters.  rv_scene_step then advances to the
 * next segment boundary: every character whose segment ended chooses its
 * opponent, solves the pair's matrix game at the continuous pair state and
 * samples its action with the scene's seeded generator; then all segments
 * play at once while bullets fly and captures are checked.  The same seed
 * and inputs give the same scene, bit for bit.
 */
#ifndef RIVALS_SCENE_H
#define RIVALS_SCENE_H

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------ root motion */

/* The local root pose at fraction u in [0, 1] of a number-only action: a
 * cubic Hermite curve from the origin (heading 0) to (dx, dy) (heading dth),
 * with the heading turning at a constant rate.  Straight actions move at
 * constant speed; u = 0 gives the origin and u = 1 the move exactly. */
rv_pose rv_move_arc(rv_move m, double u);

/* ------------------------------------------------------------- scenes */

typedef struct rv_scene rv_scene;

typedef struct rv_scene_opts {
    uint64_t seed;         /* the generator's seed (default 1) */
    double radius;         /* team rule: opponents within radius (default 10 m) */
    double capture_radius; /* > 0: a team-A member within it catches a team-B one */
    double fire_interval;  /* > 0: every character fires every fire_interval s */
    double bullet_speed;   /* m/s (default 10) */
    double bullet_range;   /* m (default 15) */
    double hit_radius;     /* m (default 0.4) */
    double fps;            /* recorded root frames per second (default 30; 0 = none) */
    double substep;        /* longest simulation sub-step for hits and captures (1/60 s) */
} rv_scene_opts;

void rv_scene_opts_init(rv_scene_opts *o);

/* A policy for one pairing: the reduced one-on-one game of a team-A member
 * (player A, actions 0..na-1) and a team-B member (player B).  value(s) is
 * V at the pair state s in A's frame; strategy(s) solves the game there and
 * writes both mixed strategies from that one solve.  free (may be NULL) is
 * called on ud when the scene is freed. */
typedef struct rv_scene_policy {
    int na, nb;
    double (*value)(void *ud, rv_pose s);
    int (*strategy)(void *ud, rv_pose s, double *value, double *x, double *y, rv_error *err);
    void (*free)(void *ud);
    void *ud;
} rv_scene_policy;

rv_scene *rv_scene_new(const rv_scene_opts *o, rv_error *err);
void rv_scene_free(rv_scene *sc);

/* Adds an action set (n moves, each lasting duration seconds); returns its
 * index (>= 0) or a negative error code. */
int rv_scene_add_set(rv_scene *sc, const char *name, int n, const rv_move *moves, double duration,
                     rv_error *err);
/* Optional root path of action a of a set: np >= 2 local poses at uniform
 * times over the segment (first = origin, last = the move), e.g. from a clip.
 * Without one the action follows rv_move_arc. */
int rv_scene_set_path(rv_scene *sc, int set, int action, int np, const rv_pose *path,
                      rv_error *err);
/* The policy governing team-A members of set_a facing team-B members of
 * set_b.  The scene copies p; p->ud must stay valid until the scene is freed
 * (then p->free is called, also when this call fails). */
int rv_scene_add_pairing(rv_scene *sc, int set_a, int set_b, const rv_scene_policy *p,
                         rv_error *err);
/* The pairing governed by a trained pose model (DESIGN eq. 10/11 through
 * rv_model_strategy; fn/ud as there, NULL = the model's own reward).  The
 * model's action sets must match the scene's sets (count, moves, duration).
 * The model must outlive the scene. */
int rv_scene_add_model(rv_scene *sc, int set_a, int set_b, const rv_model *m, rv_reward_fn fn,
                       void *ud, rv_error *err);

enum { RV_TEAM_A = 0, RV_TEAM_B = 1 };

/* Adds a character at world pose w; returns its index (>= 0) or a negative
 * error code.  Characters cannot be added once the scene has stepped. */
int rv_scene_add_character(rv_scene *sc, int team, int set, rv_pose w, rv_error *err);

/* An opponent the team rule considers: the pair state (in the team-A
 * member's frame), its V and the distance between the roots. */
typedef struct rv_scene_candidate {
    int id;
    double value, distance;
    rv_pose state;
} rv_scene_candidate;

/* Replaces the team rule: called for character who with the candidates the
 * rule would consider (opponents within radius, else the nearest), best
 * first by the default rule.  Set *choice to an active opponent's index, or
 * to -1 for the default rule's pick.  Return RV_OK or an error code. */
typedef int (*rv_scene_choose_fn)(void *ud, const rv_scene *sc, int who,
                                  const rv_scene_candidate *cand, int n, int *choice,
                                  rv_error *err);
void rv_scene_set_chooser(rv_scene *sc, rv_scene_choose_fn fn, void *ud);

/* Advances to the next segment boundary (decisions, then the segments play).
 * Returns RV_OK, or an error code with the scene unchanged.  A scene that is
 * over (a team is down) does not change. */
int rv_scene_step(rv_scene *sc, rv_error *err);
/* Steps until the time reaches t_end or the scene is over. */
int rv_scene_run_until(rv_scene *sc, double t_end, rv_error *err);

double rv_scene_time(const rv_scene *sc);
int rv_scene_over(const rv_scene *sc);
int rv_scene_count(const rv_scene *sc);
int rv_scene_sets(const rv_scene *sc);
const char *rv_scene_set_name(const rv_scene *sc, int set);
int rv_scene_set_size(const rv_scene *sc, int set);
rv_move rv_scene_set_move(const rv_scene *sc, int set, int action);
double rv_scene_set_duration(const rv_scene *sc, int set);
const rv_scene_opts *rv_scene_get_opts(const rv_scene *sc);

typedef enum rv_scene_status {
    RV_ACTIVE = 0,
    RV_CAUGHT = 1, /* stopped by a capture */
    RV_HIT = 2     /* stopped by a bullet */
} rv_scene_status;

typedef struct rv_scene_char {
    int team, set;
    rv_scene_status status;
    double stop_time; /* when it stopped (status != RV_ACTIVE) */
    rv_pose start;    /* world pose at time 0 */
    rv_pose pose;     /* world pose now */
    int opponent;     /* the opponent of the current segment, -1 before the first */
    int switches;     /* decisions whose opponent differs from the previous one */
    long ndecisions;
} rv_scene_char;

/* Fills *out for character i; returns 0 if i is out of range. */
int rv_scene_character(const rv_scene *sc, int i, rv_scene_char *out);

/* One decision of one character at a segment boundary. */
typedef struct rv_scene_decision {
    double time;
    rv_pose pose;  /* the character's world pose then */
    int opponent;  /* the chosen opponent */
    rv_pose state; /* pair state in the team-A member's frame */
    double value;  /* value of the solved matrix game (A's return) */
    int action;    /* sampled from the strategy */
    long strategy; /* offset of its n probabilities in rv_scene_strategies */
} rv_scene_decision;

/* The decisions of character i, in time order (*n of them). */
const rv_scene_decision *rv_scene_decisions(const rv_scene *sc, int i, long *n);
const double *rv_scene_strategies(const rv_scene *sc);

typedef enum rv_scene_event_kind {
    RV_EVENT_FIRED = 0,
    RV_EVENT_HIT = 1,
    RV_EVENT_CAUGHT = 2
} rv_scene_event_kind;

/* fired: who = the shooter; hit: who = the character hit, other = the
 * shooter; caught: who = the evader, other = the chaser.  x, y: where. */
typedef struct rv_scene_event {
    rv_scene_event_kind kind;
    double time;
    int who, other;
    long bullet; /* fired, hit: the bullet's index; else -1 */
    double x, y;
} rv_scene_event;

const rv_scene_event *rv_scene_events(const rv_scene *sc, long *n);

/* A bullet: fired at time t0 from (x0, y0) along heading phi; it flies until
 * t1, when it hit a character (target >= 0), reached its range or the scene
 * ended. */
typedef struct rv_scene_bullet {
    int shooter, target;
    double t0, t1;
    double x0, y0, phi;
} rv_scene_bullet;

const rv_scene_bullet *rv_scene_bullets(const rv_scene *sc, long *n);

/* Recorded root frames: frame k is at time k / fps; frame k of character i
 * is poses[k * count + i].  *nframes may be 0 (fps = 0). */
const rv_pose *rv_scene_frames(const rv_scene *sc, long *nframes);

/* Where the time goes: decision rounds (opponent choice plus strategy) and
 * the rest of the simulation. */
typedef struct rv_scene_stats {
    long decisions, solves, rounds;
    double decision_seconds, sim_seconds;
} rv_scene_stats;

const rv_scene_stats *rv_scene_get_stats(const rv_scene *sc);

/* --------------------------------------------------------------- PNG */

/* Writes an 8-bit RGB (channels = 3) or RGBA (4) image, rows top to bottom,
 * as a PNG file (zlib-compressed).  Written to a temporary file next to
 * path, then renamed. */
int rv_png_write(const char *path, int width, int height, int channels, const uint8_t *pixels,
                 rv_error *err);

#ifdef __cplusplus
}
#endif

#endif
