/* robot_file.c - the robot description file (robot_file.h, robots/README.md), with libyaml. */
#include "robot_file.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

#include "robot/kinematics.h"
#include "runtime/homing_path.h"

/* The rules (robots/README.md, "The file's rules"), the same in rrr_tools/robot.py and tested on
 * one corpus by both (tests/robot_corpus/): a regular file of at most ROBOT_FILE_MAX bytes; UTF-8
 * text of YAML's printable characters; one YAML document, nested at most MAX_DEPTH deep, without
 * anchors, aliases, tags or merge keys; every scalar is text (no YAML 1.1 typing: 0_978, 0x10,
 * yes are what they read), a number is decimal notation within its key's range; keys are unique,
 * every required key present, an optional section (referencing, wiring) checked like the rest when present,
 * and any other key refused. */
#define MAX_DEPTH 8

typedef struct {
    yaml_document_t *doc;
    char *err;
    unsigned errlen;
    const char *file;
    int truth; /* a plant's file (robot_load_truth): referencing's homing checks left out */
} ctx_t;

static int fail(ctx_t *c, const char *path, const char *fmt, const char *what)
{
    char why[200];
    snprintf(why, sizeof why, fmt, what);
    snprintf(c->err, c->errlen, "%s: %s: %s", c->file, path, why);
    return -1;
}

static yaml_node_t *node(ctx_t *c, int id) { return yaml_document_get_node(c->doc, id); }

static const char *key_name(ctx_t *c, const yaml_node_pair_t *p)
{
    yaml_node_t *k = node(c, p->key);
    return k && k->type == YAML_SCALAR_NODE ? (const char *)k->data.scalar.value : NULL;
}

/* The value of key in mapping n (NULL when absent). */
static yaml_node_t *get(ctx_t *c, yaml_node_t *n, const char *key)
{
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        const char *name = key_name(c, p);
        if (name && strcmp(name, key) == 0)
            return node(c, p->value);
    }
    return NULL;
}

/* Mapping n has the keys in keys[] (NULL-terminated), each once, and of optional[] (NULL or
 * NULL-terminated) any, and no other. */
static int keys_of(ctx_t *c, yaml_node_t *n, const char *path, const char *const keys[], const char *const optional[])
{
    if (!n || n->type != YAML_MAPPING_NODE)
        return fail(c, path, "%s", "must be a mapping");
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        const char *name = key_name(c, p);
        if (!name)
            return fail(c, path, "%s", "a key must be a name, not a list or a mapping");
        if (strcmp(name, "<<") == 0)
            return fail(c, path, "%s", "merge keys (<<) are not allowed: write each key out");
        int known = 0;
        for (int i = 0; keys[i]; i++)
            known |= strcmp(name, keys[i]) == 0;
        for (int i = 0; optional && optional[i]; i++)
            known |= strcmp(name, optional[i]) == 0;
        for (yaml_node_pair_t *q = n->data.mapping.pairs.start; q < p; q++) {
            const char *nq = key_name(c, q);
            if (nq && strcmp(nq, name) == 0)
                return fail(c, path, "key '%s' given twice", name);
        }
        if (!known)
            return fail(c, path, "unknown key '%s'", name);
    }
    for (int i = 0; keys[i]; i++)
        if (!get(c, n, keys[i]))
            return fail(c, path, "missing key '%s'", keys[i]);
    return 0;
}

static int keys_exactly(ctx_t *c, yaml_node_t *n, const char *path, const char *const keys[])
{
    return keys_of(c, n, path, keys, NULL);
}

/* A value's range [lo, hi]. A value <= 0 where lo > 0 reads "must be positive", one < 0 where lo
 * is 0 "must not be negative" (rrr_tools/robot.py: the same table). */
typedef struct {
    double lo, hi;
} range_t;

static const range_t R_COORD = {-100, 100};         /* base joints [m] */
static const range_t R_ANGLE = {-6.3, 6.3};         /* joint directions [rad]: a turn either way */
static const range_t R_LENGTH = {1e-4, 100};        /* [m] */
static const range_t R_MASS = {1e-6, 1e4};          /* [kg] */
static const range_t R_INERTIA = {1e-12, 1e4};      /* [kg m^2] */
static const range_t R_RATIO = {1e-2, 1e5};         /* gear ratio */
static const range_t R_ROTOR = {1e-12, 100};        /* rotor inertia [kg m^2] */
static const range_t R_CONSTANT = {1e-6, 1e3};      /* torque [N m/A] and back-emf [V s/rad] constants */
static const range_t R_OHM = {1e-6, 1e6};           /* [ohm] */
static const range_t R_FRICTION = {0, 1e4};         /* [N m s/rad] */
static const range_t R_COULOMB = {0, 1e4};          /* [N m] */
static const range_t R_BACKLASH = {0, 0.1};         /* [rad at the joint] */
static const range_t R_GRAVITY = {-100, 100};       /* [m/s^2] */
static const range_t R_SUPPLY = {0.1, 1000};        /* [V], as rrr-sim --supply */
static const range_t R_ANY = {-INFINITY, INFINITY}; /* then checked as a whole number of counts */
static const range_t R_HOME_SPEED = {1e-3, 1};      /* homing's joint speeds [rad/s] */

/* Decimal notation, whole: [+-] digits [. digits] [e [+-] digits], or [+-] . digits ... */
static int decimal(const char *s)
{
    const char *p = s;
    if (*p == '+' || *p == '-')
        p++;
    int digits = 0;
    while (*p >= '0' && *p <= '9')
        p++, digits++;
    if (*p == '.') {
        p++;
        while (*p >= '0' && *p <= '9')
            p++, digits++;
    }
    if (!digits)
        return 0;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!(*p >= '0' && *p <= '9'))
            return 0;
        while (*p >= '0' && *p <= '9')
            p++;
    }
    return *p == '\0';
}

static int number(ctx_t *c, yaml_node_t *n, const char *path, const range_t *r, double *out)
{
    if (!n || n->type != YAML_SCALAR_NODE)
        return fail(c, path, "%s", "must be a number");
    const char *s = (const char *)n->data.scalar.value;
    if (!decimal(s)) {
        if (strcmp(s, ".nan") == 0 || strcmp(s, ".NaN") == 0 || strcmp(s, ".NAN") == 0)
            return fail(c, path, "%s", "must be a finite number, got NaN");
        if (strstr(s, ".inf") || strstr(s, ".Inf") || strstr(s, ".INF"))
            return fail(c, path, "must be a finite number, got %s", s);
        return fail(c, path, "must be a number in decimal notation, got '%s'", s);
    }
    /* correctly rounded; beyond the double range it is +-HUGE_VAL (refused by the range below),
     * below it the nearest subnormal or zero, as Python's float() */
    const double v = strtod(s, NULL);
    char why[120];
    if (r->lo > 0 && !(v > 0))
        return fail(c, path, "must be positive, got %s", s);
    if (r->lo == 0 && !(v >= 0))
        return fail(c, path, "must not be negative, got %s", s);
    if (!(v >= r->lo)) {
        snprintf(why, sizeof why, "must be at least %g, got %%s", r->lo);
        return fail(c, path, why, s);
    }
    if (!(v <= r->hi)) {
        snprintf(why, sizeof why, "must be at most %g, got %%s", r->hi);
        return fail(c, path, why, s);
    }
    *out = v;
    return 0;
}

static int numbers(ctx_t *c, yaml_node_t *n, const char *path, int count, const range_t *r, double *out)
{
    if (!n || n->type != YAML_SEQUENCE_NODE)
        return fail(c, path, "%s", "must be a list");
    const int len = (int)(n->data.sequence.items.top - n->data.sequence.items.start);
    if (len != count) {
        char want[64];
        snprintf(want, sizeof want, "must be a list of %d, got %d", count, len);
        return fail(c, path, "%s", want);
    }
    for (int i = 0; i < count; i++) {
        char sub[96];
        snprintf(sub, sizeof sub, "%s[%d]", path, i);
        if (number(c, node(c, n->data.sequence.items.start[i]), sub, r, &out[i]))
            return -1;
    }
    return 0;
}

/* A per-leg group: one mapping for the three legs, or a list of three mappings; the keys of
 * optional (NULL or NULL-terminated, ranges opt_ranges, into opt_out) may be left out, 0 then. */
static int per_leg_opt(ctx_t *c, yaml_node_t *n, const char *key, const char *const keys[],
                       const range_t *const ranges[], double *const out[], const char *const optional[],
                       const range_t *const opt_ranges[], double *const opt_out[])
{
    if (!n)
        return fail(c, key, "%s", "missing");
    const int list = n->type == YAML_SEQUENCE_NODE;
    if (list && n->data.sequence.items.top - n->data.sequence.items.start != 3) {
        char want[64];
        snprintf(want, sizeof want, "a list must have one entry per leg (3), got %d",
                 (int)(n->data.sequence.items.top - n->data.sequence.items.start));
        return fail(c, key, "%s", want);
    }
    for (int leg = 0; leg < 3; leg++) {
        yaml_node_t *m = list ? node(c, n->data.sequence.items.start[leg]) : n;
        char path[64];
        if (list)
            snprintf(path, sizeof path, "%s[%d]", key, leg);
        else
            snprintf(path, sizeof path, "%s", key);
        if (keys_of(c, m, path, keys, optional))
            return -1;
        for (int k = 0; keys[k]; k++) {
            char sub[96];
            snprintf(sub, sizeof sub, "%s.%s", path, keys[k]);
            if (number(c, get(c, m, keys[k]), sub, ranges[k], &out[k][leg]))
                return -1;
        }
        for (int k = 0; optional && optional[k]; k++) {
            char sub[96];
            snprintf(sub, sizeof sub, "%s.%s", path, optional[k]);
            yaml_node_t *v = get(c, m, optional[k]);
            opt_out[k][leg] = 0;
            if (v && number(c, v, sub, opt_ranges[k], &opt_out[k][leg]))
                return -1;
        }
        if (!list && leg == 0) {
            for (int k = 0; keys[k]; k++)
                out[k][1] = out[k][2] = out[k][0];
            for (int k = 0; optional && optional[k]; k++)
                opt_out[k][1] = opt_out[k][2] = opt_out[k][0];
        }
        if (!list)
            break;
    }
    return 0;
}

static int per_leg(ctx_t *c, yaml_node_t *n, const char *key, const char *const keys[], const range_t *const ranges[],
                   double *const out[])
{
    return per_leg_opt(c, n, key, keys, ranges, out, NULL, NULL, NULL);
}

/* The poses the set-up checks start from: rings about the base's centroid out to half its
 * circumradius (the centre, then 6 rings of 12), phi within +-0.45 rad in 7 steps; guess n of
 * BASE_GUESSES in that order. */
#define BASE_GUESSES ((1 + 6 * 12) * 7)
static void base_guess(const robot_desc_t *d, int n, real_t x[3])
{
    const double cx = (d->base[0][0] + d->base[1][0] + d->base[2][0]) / 3;
    const double cy = (d->base[0][1] + d->base[1][1] + d->base[2][1]) / 3;
    double span = 0;
    for (int i = 0; i < 3; i++)
        span = fmax(span, hypot(d->base[i][0] - cx, d->base[i][1] - cy));
    const int rk = n / 7, p = n % 7 - 3, ring = rk ? 1 + (rk - 1) / 12 : 0, k = rk ? (rk - 1) % 12 : 0;
    const double a = 2 * M_PI * k / 12, rad = span * ring / 12;
    x[0] = rr_from_double(cx + rad * cos(a));
    x[1] = rr_from_double(cy + rad * sin(a));
    x[2] = rr_from_double(0.15 * p);
}

/* Some pose near the middle of the base assembles in the working mode. */
static int assembles(const robot_desc_t *d)
{
    rrr_model_t m;
    robot_to_model(d, &m);
    for (int n = 0; n < BASE_GUESSES; n++) {
        real_t x[3];
        rrr_ik_t ik;
        base_guess(d, n, x);
        if (rrr_kin_ik(&m, x, NULL, NULL, &ik) == RRR_OK)
            return 1;
    }
    return 0;
}

/* The joints at their home stops assemble in the working mode: forward kinematics from the base's
 * guesses (each guess's passive angles from its inverse kinematics) converges there. */
static int home_corner_assembles(const robot_desc_t *d, double pose[3])
{
    rrr_model_t m;
    robot_to_model(d, &m);
    real_t th[3];
    for (int i = 0; i < 3; i++)
        th[i] = rr_from_double(d->stop[i][d->home[i]]);
    for (int n = 0; n < BASE_GUESSES; n++) {
        real_t x[3];
        rrr_ik_t ik;
        base_guess(d, n, x);
        if (rrr_kin_ik(&m, x, NULL, NULL, &ik) != RRR_OK)
            continue;
        real_t y[RRR_NY] = {ik.beta[0], ik.beta[1], ik.beta[2], x[0], x[1], x[2]};
        if (rrr_kin_fk(&m, th, y, RR(1e-5), 50) == RRR_OK) {
            for (int i = 0; i < 3; i++)
                pose[i] = rr_to_double(y[3 + i]);
            return 1;
        }
    }
    return 0;
}

/* Homing's path (firmware/runtime/homing.h, step 2: each joint at its speed toward its home
 * stop, the fastest moving HOME_PATH_STEP a step) from every start on a grid, quasi-static: the
 * forward kinematics continued along it stays in the working mode and on the branch. The starts:
 * poses over the base's bounding box every span / 12 (span: the base's circumradius), phi from
 * -HOME_PHI to HOME_PHI every 0.1 rad, whose inverse kinematics holds (clear of the singularity
 * thresholds) and whose joints lie HOME_MARGIN inside the stops. 1 when every path is clear;
 * else 0 with the first start that is not in from. */
#define HOME_PHI 0.5
#define HOME_MARGIN 0.05
#define HOME_PATH_STEP 0.02
#define HOME_PARK_PAST 0.02 /* [rad] the park checked this far past the index angles */
/* The quasi-static path from joints th (passive angles and pose y6 there) with each joint moving
 * at its speed toward its target until it is there: 1 when the forward kinematics continued along
 * it stays in the working mode and on the branch, with the margin homing's own path check keeps
 * (RRR_HOMING_SING_MIN): a start in the region it checks is not refused by that check. */
static int path_clear(const rrr_model_t *m, const robot_desc_t *d, real_t th[3], real_t y6[RRR_NY],
                      const double target[3])
{
    double vmax = 0;
    for (int i = 0; i < 3; i++)
        vmax = fmax(vmax, d->home_speed[i]);
    for (int step = 0; step < 100000; step++) {
        real_t th1[3];
        int moving = 0;
        for (int i = 0; i < 3; i++) {
            const double to = target[i], now = rr_to_double(th[i]);
            const double st = HOME_PATH_STEP * d->home_speed[i] / vmax;
            th1[i] = rr_from_double(fabs(to - now) <= st ? to : now + (to > now ? st : -st));
            moving |= th1[i] != th[i];
        }
        if (!moving)
            return 1;
        rrr_kin_eval_t ev;
        if (rrr_kin_follow_clear(m, th, th1, y6, 4, RRR_HOMING_SING_MIN) != RRR_OK ||
            rrr_kin_eval(m, th1, y6, &ev) != RRR_OK || rrr_kin_mode(m, &ev) != RRR_OK)
            return 0;
        for (int i = 0; i < 3; i++)
            th[i] = th1[i];
    }
    return 0;
}

static int homing_paths_clear(const robot_desc_t *d, double from[3])
{
    rrr_model_t m;
    robot_to_model(d, &m);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY}, cx = 0, cy = 0, span = 0;
    for (int i = 0; i < 3; i++) {
        for (int k = 0; k < 2; k++)
            lo[k] = fmin(lo[k], d->base[i][k]), hi[k] = fmax(hi[k], d->base[i][k]);
        cx += d->base[i][0] / 3, cy += d->base[i][1] / 3;
    }
    for (int i = 0; i < 3; i++)
        span = fmax(span, hypot(d->base[i][0] - cx, d->base[i][1] - cy));
    const double dxy = span / 12;
    double corner[3];
    for (int i = 0; i < 3; i++)
        corner[i] = d->stop[i][d->home[i]];
    for (double x = lo[0]; x <= hi[0] + 1e-9; x += dxy)
        for (double y = lo[1]; y <= hi[1] + 1e-9; y += dxy)
            for (int ph = -5; ph <= 5; ph++) {
                const real_t X[3] = {rr_from_double(x), rr_from_double(y), rr_from_double(HOME_PHI * ph / 5)};
                rrr_ik_t ik;
                if (rrr_kin_ik(&m, X, NULL, NULL, &ik) != RRR_OK)
                    continue;
                int inside = 1;
                for (int i = 0; i < 3; i++) {
                    const double t = rr_to_double(ik.theta[i]);
                    inside &= t > d->stop[i][0] + HOME_MARGIN && t < d->stop[i][1] - HOME_MARGIN;
                }
                if (!inside)
                    continue;
                real_t y6[RRR_NY] = {ik.beta[0], ik.beta[1], ik.beta[2], X[0], X[1], X[2]};
                real_t th[3] = {ik.theta[0], ik.theta[1], ik.theta[2]};
                if (!path_clear(&m, d, th, y6, corner)) {
                    from[0] = x, from[1] = y, from[2] = HOME_PHI * ph / 5;
                    return 0;
                }
            }
    /* step 3: from the corner away to the index angles, the same for every start; and to the
     * index angles with any of the joints HOME_PARK_PAST beyond its own: each joint brakes after
     * its edge and parks a little past it (0.0035 rad at the paper's speeds) while the others
     * may still move on, where an index pose within a hair of a singularity would carry the
     * platform across it */
    const real_t hp[3] = {rr_from_double(d->home_pose[0]), rr_from_double(d->home_pose[1]),
                          rr_from_double(d->home_pose[2])};
    rrr_ik_t ik;
    if (rrr_kin_ik(&m, hp, NULL, NULL, &ik) != RRR_OK)
        return 0;
    for (int past = 0; past < 8; past++) {
        real_t th[3], y6[RRR_NY];
        double to[3];
        for (int i = 0; i < 3; i++) {
            th[i] = rr_from_double(corner[i]);
            y6[i] = ik.beta[i];
            y6[3 + i] = hp[i];
            to[i] = d->index_angle[i] + (past >> i & 1 ? (d->home[i] ? -HOME_PARK_PAST : HOME_PARK_PAST) : 0.0);
        }
        if (!path_clear(&m, d, th, y6, to)) {
            memcpy(from, d->home_pose, 3 * sizeof *from);
            return 0;
        }
    }
    return 1;
}

/* The name: 1 to 63 characters of printable ASCII (it travels in the run information and logs). */
static int name_ok(const yaml_node_t *n)
{
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.length == 0 || n->data.scalar.length > 63)
        return 0;
    for (size_t i = 0; i < n->data.scalar.length; i++)
        if (n->data.scalar.value[i] < 0x20 || n->data.scalar.value[i] > 0x7e)
            return 0;
    return 1;
}

/* encoder.counts_per_motor_rev (optional): a whole number of counts per motor turn, the index's
 * period, with counts_per_rev = counts_per_motor_rev x each leg's gear_ratio. */
static int motor_counts(ctx_t *c, yaml_node_t *e, robot_desc_t *d)
{
    yaml_node_t *n = get(c, e, "counts_per_motor_rev");
    d->counts_per_motor_rev = 0;
    if (!n)
        return 0;
    double v;
    if (number(c, n, "encoder.counts_per_motor_rev", &R_ANY, &v))
        return -1;
    if (v != floor(v) || v < 4 || v > d->counts_per_rev)
        return fail(c, "encoder.counts_per_motor_rev",
                    "must be a whole number of counts from 4 to counts_per_rev, got %s",
                    (const char *)n->data.scalar.value);
    for (int i = 0; i < 3; i++)
        if (fabs(v * d->r[i] - d->counts_per_rev) > 1e-9 * d->counts_per_rev) {
            char why[160];
            snprintf(why, sizeof why,
                     "times drive[%d].gear_ratio %g must be counts_per_rev %ld (the encoder on the motor), got %%s", i,
                     d->r[i], (long)d->counts_per_rev);
            return fail(c, "encoder.counts_per_motor_rev", why, (const char *)n->data.scalar.value);
        }
    d->counts_per_motor_rev = (int32_t)v;
    return 0;
}

/* wiring (optional): motor_sign and encoder_sign, three of +1 or -1 each. */
static int wiring(ctx_t *c, yaml_node_t *w, robot_desc_t *d)
{
    for (int i = 0; i < 3; i++)
        d->motor_sign[i] = d->encoder_sign[i] = 1;
    if (!w)
        return 0;
    static const char *const keys[] = {"motor_sign", "encoder_sign", NULL};
    if (keys_exactly(c, w, "wiring", keys))
        return -1;
    int *const out[] = {d->motor_sign, d->encoder_sign};
    for (int k = 0; k < 2; k++) {
        char path[32];
        double v[3];
        snprintf(path, sizeof path, "wiring.%s", keys[k]);
        if (numbers(c, get(c, w, keys[k]), path, 3, &R_ANY, v))
            return -1;
        for (int i = 0; i < 3; i++) {
            if (v[i] != 1 && v[i] != -1) {
                char sub[48], got[32];
                snprintf(sub, sizeof sub, "%s[%d]", path, i);
                snprintf(got, sizeof got, "%g", v[i]);
                return fail(c, sub, "must be 1 or -1, got %s", got);
            }
            out[k][i] = (int)v[i];
        }
    }
    return 0;
}

/* The index's least distance from the home stop, in motor turns: closer, a stop found a little
 * off would put the reference one turn away (robots/README.md, referencing). */
#define INDEX_MARGIN 0.1

/* referencing.home: which stop each joint homes against, "min" or "max" (0 or 1 in d->home). */
static int home_sides(ctx_t *c, yaml_node_t *n, robot_desc_t *d)
{
    if (!n || n->type != YAML_SEQUENCE_NODE || n->data.sequence.items.top - n->data.sequence.items.start != 3)
        return fail(c, "referencing.home", "%s", "must be a list of three of min or max");
    for (int i = 0; i < 3; i++) {
        yaml_node_t *v = node(c, n->data.sequence.items.start[i]);
        const char *t = v && v->type == YAML_SCALAR_NODE ? (const char *)v->data.scalar.value : NULL;
        char path[48];
        snprintf(path, sizeof path, "referencing.home[%d]", i);
        if (!t || (strcmp(t, "min") != 0 && strcmp(t, "max") != 0))
            return fail(c, path, "must be min or max, got %s", t ? t : "(not a word)");
        d->home[i] = strcmp(t, "max") == 0;
    }
    return 0;
}

/* referencing (optional): stops [[min, max] x 3] and index_angle [3] [rad], home [3] (min or max),
 * with encoder.counts_per_motor_rev; each index within (INDEX_MARGIN, 1 - INDEX_MARGIN) of a motor
 * turn away from its home stop, into the joint's range. */
static int referencing(ctx_t *c, yaml_node_t *r, robot_desc_t *d)
{
    d->referenced = 0;
    if (!r)
        return 0;
    static const char *const keys[] = {"stops", "home", "index_angle", "speed", NULL};
    if (keys_exactly(c, r, "referencing", keys))
        return -1;
    if (!d->counts_per_motor_rev)
        return fail(c, "referencing", "%s", "needs encoder.counts_per_motor_rev (the index comes once per motor turn)");
    yaml_node_t *s = get(c, r, "stops");
    if (s->type != YAML_SEQUENCE_NODE || s->data.sequence.items.top - s->data.sequence.items.start != 3)
        return fail(c, "referencing.stops", "%s", "must be a list of three [min, max]");
    for (int i = 0; i < 3; i++) {
        char path[48];
        snprintf(path, sizeof path, "referencing.stops[%d]", i);
        if (numbers(c, node(c, s->data.sequence.items.start[i]), path, 2, &R_ANGLE, d->stop[i]))
            return -1;
        if (!(d->stop[i][1] - d->stop[i][0] > 2 * M_PI / d->r[i]))
            return fail(c, path, "%s", "max must be more than one motor turn (2 pi / gear_ratio) above min");
    }
    if (home_sides(c, get(c, r, "home"), d) ||
        numbers(c, get(c, r, "index_angle"), "referencing.index_angle", 3, &R_ANGLE, d->index_angle) ||
        numbers(c, get(c, r, "speed"), "referencing.speed", 3, &R_HOME_SPEED, d->home_speed))
        return -1;
    for (int i = 0; i < 3 && !c->truth; i++) {
        const double turn = 2 * M_PI / d->r[i];
        const double past =
            d->home[i] ? (d->stop[i][1] - d->index_angle[i]) / turn : (d->index_angle[i] - d->stop[i][0]) / turn;
        if (!(past >= INDEX_MARGIN && past <= 1 - INDEX_MARGIN)) {
            char path[48], why[200], got[32];
            snprintf(path, sizeof path, "referencing.index_angle[%d]", i);
            snprintf(
                why, sizeof why,
                "must lie %g to %g of a motor turn (%.4g rad) from the %s stop %g into the range, got %%s (%.3g of "
                "a turn)",
                INDEX_MARGIN, 1 - INDEX_MARGIN, turn, d->home[i] ? "max" : "min", d->stop[i][d->home[i]], past);
            snprintf(got, sizeof got, "%g", d->index_angle[i]);
            return fail(c, path, why, got);
        }
    }
    double pose[3];
    if (c->truth) { /* the plant: what it is, whether homing could work on it or not */
        d->referenced = 1;
        if (home_corner_assembles(d, pose))
            memcpy(d->home_pose, pose, sizeof pose);
        return 0;
    }
    if (!home_corner_assembles(d, pose)) {
        char why[160];
        snprintf(why, sizeof why, "the home corner (%g, %g, %g) rad does not assemble in the working mode",
                 d->stop[0][d->home[0]], d->stop[1][d->home[1]], d->stop[2][d->home[2]]);
        return fail(c, "referencing.stops, referencing.home", "%s", why);
    }
    for (int i = 0; i < 3; i++)
        d->home_pose[i] = pose[i];
    double from[3];
    if (!homing_paths_clear(d, from)) {
        char why[160];
        snprintf(why, sizeof why,
                 "homing's path from (%.3g, %.3g, %.3g) crosses a singularity or leaves the working mode: "
                 "other speeds, stops or home",
                 from[0], from[1], from[2]);
        return fail(c, "referencing.speed", "%s", why);
    }
    d->referenced = 1;
    return 0;
}

/* friction.coulomb (optional, 0 when absent): one torque for the three active joints, or a list
 * of three [N m]. */
static int coulomb(ctx_t *c, yaml_node_t *f, robot_desc_t *d)
{
    yaml_node_t *v = get(c, f, "coulomb");
    if (!v)
        return 0;
    if (v->type == YAML_SEQUENCE_NODE)
        return numbers(c, v, "friction.coulomb", 3, &R_COULOMB, d->coulomb);
    if (number(c, v, "friction.coulomb", &R_COULOMB, &d->coulomb[0]))
        return -1;
    d->coulomb[1] = d->coulomb[2] = d->coulomb[0];
    return 0;
}

static int parse(ctx_t *c, robot_desc_t *d)
{
    static const char *const top[] = {"name",     "base",    "platform", "link1",  "link2", "drive",
                                      "friction", "gravity", "encoder",  "supply", NULL};
    /* optional top-level sections (each also in robot.py's OPTIONAL, in robots/README.md and in
     * the corpus, with and without it) */
    static const char *const optional[] = {"referencing", "wiring", NULL};
    static const char *const plat[] = {"radius", "joint_angles", "mass", "inertia", NULL};
    static const char *const link[] = {"length", "mass", "inertia", NULL};
    static const range_t *const link_r[] = {&R_LENGTH, &R_MASS, &R_INERTIA};
    static const char *const drive[] = {"gear_ratio",        "rotor_inertia", "torque_constant",
                                        "back_emf_constant", "resistance",    NULL};
    static const range_t *const drive_r[] = {&R_RATIO, &R_ROTOR, &R_CONSTANT, &R_CONSTANT, &R_OHM};
    static const char *const drive_opt[] = {"backlash", NULL}; /* the plant's: the gear's play */
    static const range_t *const drive_opt_r[] = {&R_BACKLASH};
    static const char *const fric[] = {"viscous", NULL};
    static const char *const fric_opt[] = {"coulomb", NULL}; /* the plant's, on the active joints */
    static const char *const enc[] = {"counts_per_rev", NULL};
    static const char *const enc_opt[] = {"counts_per_motor_rev", NULL};
    yaml_node_t *root = yaml_document_get_root_node(c->doc);
    if (!root)
        return fail(c, "(file)", "%s", "is empty");
    if (keys_of(c, root, "(top level)", top, optional))
        return -1;
    yaml_node_t *n = get(c, root, "name");
    if (!name_ok(n))
        return fail(c, "name", "%s", "must be a text of 1 to 63 characters (printable ASCII)");
    memcpy(d->name, n->data.scalar.value, n->data.scalar.length + 1);
    yaml_node_t *b = get(c, root, "base");
    if (b->type != YAML_SEQUENCE_NODE || b->data.sequence.items.top - b->data.sequence.items.start != 3)
        return fail(c, "base", "%s", "must be a list of three points [x, y]");
    for (int i = 0; i < 3; i++) {
        char path[32];
        snprintf(path, sizeof path, "base[%d]", i);
        if (numbers(c, node(c, b->data.sequence.items.start[i]), path, 2, &R_COORD, d->base[i]))
            return -1;
    }
    yaml_node_t *p = get(c, root, "platform");
    if (keys_exactly(c, p, "platform", plat) ||
        number(c, get(c, p, "radius"), "platform.radius", &R_LENGTH, &d->radius) ||
        numbers(c, get(c, p, "joint_angles"), "platform.joint_angles", 3, &R_ANGLE, d->alpha) ||
        number(c, get(c, p, "mass"), "platform.mass", &R_MASS, &d->m3) ||
        number(c, get(c, p, "inertia"), "platform.inertia", &R_INERTIA, &d->J3))
        return -1;
    double *const l1[] = {d->l1, d->m1, d->J1}, *const l2[] = {d->l2, d->m2, d->J2};
    double *const dr[] = {d->r, d->Jm, d->Km, d->Ke, d->Ra}, *const dr_opt[] = {d->backlash};
    if (per_leg(c, get(c, root, "link1"), "link1", link, link_r, l1) ||
        per_leg(c, get(c, root, "link2"), "link2", link, link_r, l2) ||
        per_leg_opt(c, get(c, root, "drive"), "drive", drive, drive_r, dr, drive_opt, drive_opt_r, dr_opt))
        return -1;
    yaml_node_t *f = get(c, root, "friction"), *e = get(c, root, "encoder");
    double cpr;
    if (keys_of(c, f, "friction", fric, fric_opt) ||
        number(c, get(c, f, "viscous"), "friction.viscous", &R_FRICTION, &d->friction) || coulomb(c, f, d) ||
        number(c, get(c, root, "gravity"), "gravity", &R_GRAVITY, &d->gravity) ||
        keys_of(c, e, "encoder", enc, enc_opt))
        return -1;
    yaml_node_t *cn = get(c, e, "counts_per_rev");
    if (number(c, cn, "encoder.counts_per_rev", &R_ANY, &cpr))
        return -1;
    if (cpr != floor(cpr) || cpr < 4 || cpr > 2147483647.0)
        return fail(c, "encoder.counts_per_rev", "must be a whole number of counts in [4, 2^31), got %s",
                    (const char *)cn->data.scalar.value);
    d->counts_per_rev = (int32_t)cpr;
    if (number(c, get(c, root, "supply"), "supply", &R_SUPPLY, &d->supply) || motor_counts(c, e, d) ||
        wiring(c, get(c, root, "wiring"), d) || referencing(c, get(c, root, "referencing"), d))
        return -1;
    if (!assembles(d))
        return fail(c, "base, platform, link1, link2", "%s",
                    "no pose near the middle of the base assembles in the working mode (elbows Delta_s(-1,-1,-1), "
                    "det A < 0, clear of singularities)");
    return 0;
}

/* The bytes are UTF-8 (strict: no overlong form, surrogate or code point beyond U+10FFFF) of
 * YAML's printable characters (tab, line breaks, U+0020..U+007E, U+0085, U+00A0..U+D7FF,
 * U+E000..U+FFFD without U+FEFF but as the first, U+10000..U+10FFFF). 0, or -1 with the reason. */
static int text_ok(const unsigned char *s, size_t n, const char *path, char *err, unsigned errlen)
{
    for (size_t i = 0; i < n;) {
        const unsigned b = s[i];
        unsigned cp, len;
        if (b < 0x80)
            cp = b, len = 1;
        else if (b >= 0xc2 && b <= 0xdf)
            cp = b & 0x1f, len = 2;
        else if (b >= 0xe0 && b <= 0xef)
            cp = b & 0x0f, len = 3;
        else if (b >= 0xf0 && b <= 0xf4)
            cp = b & 0x07, len = 4;
        else
            len = 0, cp = 0;
        int ok = len > 0 && i + len <= n;
        for (unsigned k = 1; ok && k < len; k++) {
            const unsigned cb = s[i + k];
            unsigned lo = 0x80, hi = 0xbf;
            if (k == 1 && b == 0xe0)
                lo = 0xa0;
            if (k == 1 && b == 0xed)
                hi = 0x9f;
            if (k == 1 && b == 0xf0)
                lo = 0x90;
            if (k == 1 && b == 0xf4)
                hi = 0x8f;
            ok = cb >= lo && cb <= hi;
            cp = (cp << 6) | (cb & 0x3f);
        }
        if (!ok) {
            snprintf(err, errlen, "%s: byte %zu: not UTF-8 text", path, i);
            return -1;
        }
        const int printable = cp == 0x09 || cp == 0x0a || cp == 0x0d || (cp >= 0x20 && cp <= 0x7e) || cp == 0x85 ||
                              (cp >= 0xa0 && cp <= 0xd7ff) ||
                              (cp >= 0xe000 && cp <= 0xfffd && (cp != 0xfeff || i == 0)) || cp >= 0x10000;
        if (!printable) {
            snprintf(err, errlen, "%s: byte %zu: character U+%04X is not allowed (YAML takes printable text)", path, i,
                     cp);
            return -1;
        }
        i += len;
    }
    return 0;
}

/* The structure, event by event, before any tree is built: one document, at most MAX_DEPTH
 * deep, no anchor, alias or tag. 0, or -1 with the reason. */
static int events_ok(const unsigned char *buf, size_t n, const char *path, char *err, unsigned errlen)
{
    yaml_parser_t parser;
    yaml_parser_initialize(&parser);
    yaml_parser_set_encoding(&parser, YAML_UTF8_ENCODING);
    yaml_parser_set_input_string(&parser, buf, n);
    int rc = 0, depth = 0, docs = 0, done = 0;
    while (!done && rc == 0) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&parser, &ev)) {
            snprintf(err, errlen, "%s:%zu:%zu: not YAML: %s", path, parser.problem_mark.line + 1,
                     parser.problem_mark.column + 1, parser.problem ? parser.problem : "parse error");
            rc = -1;
            break;
        }
        const size_t line = ev.start_mark.line + 1, col = ev.start_mark.column + 1;
        const yaml_char_t *anchor = NULL, *tag = NULL;
        switch (ev.type) {
        case YAML_STREAM_END_EVENT: done = 1; break;
        case YAML_DOCUMENT_START_EVENT:
            if (++docs > 1) {
                snprintf(err, errlen, "%s:%zu:%zu: a second YAML document: a robot file holds one", path, line, col);
                rc = -1;
            }
            break;
        case YAML_ALIAS_EVENT:
            snprintf(err, errlen, "%s:%zu:%zu: aliases (*%s) are not allowed: write the value out", path, line, col,
                     (const char *)ev.data.alias.anchor);
            rc = -1;
            break;
        case YAML_SCALAR_EVENT: anchor = ev.data.scalar.anchor, tag = ev.data.scalar.tag; break;
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT:
            anchor =
                ev.type == YAML_SEQUENCE_START_EVENT ? ev.data.sequence_start.anchor : ev.data.mapping_start.anchor;
            tag = ev.type == YAML_SEQUENCE_START_EVENT ? ev.data.sequence_start.tag : ev.data.mapping_start.tag;
            if (++depth > MAX_DEPTH) {
                snprintf(err, errlen, "%s:%zu:%zu: nested deeper than %d levels", path, line, col, MAX_DEPTH);
                rc = -1;
            }
            break;
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT: depth--; break;
        default: break;
        }
        if (rc == 0 && anchor) {
            snprintf(err, errlen, "%s:%zu:%zu: anchors (&%s) are not allowed", path, line, col, (const char *)anchor);
            rc = -1;
        } else if (rc == 0 && tag) {
            snprintf(err, errlen, "%s:%zu:%zu: tags (%s) are not allowed: write the plain value", path, line, col,
                     (const char *)tag);
            rc = -1;
        }
        yaml_event_delete(&ev);
    }
    yaml_parser_delete(&parser);
    return rc;
}

/* The whole file, if it is a regular file of at most ROBOT_FILE_MAX bytes (a FIFO, a device or a
 * directory is refused without reading: /dev/zero would never end). malloc'ed, or NULL. */
static unsigned char *read_whole(const char *path, size_t *len, char *err, unsigned errlen)
{
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC); /* a FIFO's open does not wait */
    if (fd < 0) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    unsigned char *buf = NULL;
    if (fstat(fd, &st) != 0)
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
    else if (S_ISDIR(st.st_mode))
        snprintf(err, errlen, "%s: is a directory (expected a robot description file)", path);
    else if (!S_ISREG(st.st_mode))
        snprintf(err, errlen, "%s: not a regular file (a FIFO, a device or a socket: refused)", path);
    else if (st.st_size > ROBOT_FILE_MAX)
        snprintf(err, errlen, "%s: %lld bytes: larger than the %d a robot file may be", path, (long long)st.st_size,
                 ROBOT_FILE_MAX);
    else if (!(buf = malloc((size_t)ROBOT_FILE_MAX + 1)))
        snprintf(err, errlen, "%s: out of memory", path);
    else {
        size_t n = 0;
        int failed = 0;
        for (;;) { /* until the end, however the file grows meanwhile, never beyond the bound */
            const ssize_t r = read(fd, buf + n, (size_t)ROBOT_FILE_MAX + 1 - n);
            if (r < 0 && errno == EINTR)
                continue;
            if (r < 0) {
                snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
                failed = 1;
                break;
            }
            n += (size_t)r;
            if (r == 0 || n > (size_t)ROBOT_FILE_MAX)
                break;
        }
        if (!failed && n > (size_t)ROBOT_FILE_MAX) {
            snprintf(err, errlen, "%s: larger than the %d bytes a robot file may be", path, ROBOT_FILE_MAX);
            failed = 1;
        }
        if (!failed) {
            close(fd);
            *len = n;
            return buf;
        }
        free(buf);
        buf = NULL;
    }
    close(fd);
    return NULL;
}

static int load(const char *path, robot_desc_t *d, char *err, unsigned errlen, int truth);

int robot_load(const char *path, robot_desc_t *d, char *err, unsigned errlen) { return load(path, d, err, errlen, 0); }

int robot_load_truth(const char *path, robot_desc_t *d, char *err, unsigned errlen)
{
    return load(path, d, err, errlen, 1);
}

static int load(const char *path, robot_desc_t *d, char *err, unsigned errlen, int truth)
{
    memset(d, 0, sizeof *d);
    if (errlen)
        err[0] = '\0';
    size_t n = 0;
    unsigned char *buf = read_whole(path, &n, err, errlen);
    if (!buf)
        return -1;
    uint32_t h = 2166136261u; /* FNV-1a of the bytes that are parsed */
    for (size_t i = 0; i < n; i++)
        h = (h ^ buf[i]) * 16777619u;
    int rc = -1;
    if (text_ok(buf, n, path, err, errlen) == 0 && events_ok(buf, n, path, err, errlen) == 0) {
        yaml_parser_t parser;
        yaml_document_t doc;
        yaml_parser_initialize(&parser);
        yaml_parser_set_encoding(&parser, YAML_UTF8_ENCODING);
        yaml_parser_set_input_string(&parser, buf, n);
        if (!yaml_parser_load(&parser, &doc)) {
            snprintf(err, errlen, "%s:%zu:%zu: not YAML: %s", path, parser.problem_mark.line + 1,
                     parser.problem_mark.column + 1, parser.problem ? parser.problem : "parse error");
        } else {
            ctx_t c = {&doc, err, errlen, path, truth};
            rc = parse(&c, d);
            yaml_document_delete(&doc);
        }
        yaml_parser_delete(&parser);
    }
    free(buf);
    if (rc == 0) {
        snprintf(d->path, sizeof d->path, "%s", path);
        d->hash = h;
    }
    return rc;
}

void robot_paper(robot_desc_t *d)
{
    memset(d, 0, sizeof *d);
    snprintf(d->name, sizeof d->name, "paper-3rrr");
    snprintf(d->path, sizeof d->path, "(built in: the paper's robot)");
    const double L = 1.2;
    const double base[3][2] = {{0, 0}, {L, 0}, {L / 2, L * sqrt(3.0) / 2}};
    memcpy(d->base, base, sizeof base);
    d->radius = 0.2 / sqrt(3.0);
    d->alpha[0] = 7 * M_PI / 6, d->alpha[1] = -M_PI / 6, d->alpha[2] = M_PI / 2;
    d->m3 = 0.978, d->J3 = 0.007;
    for (int i = 0; i < 3; i++) {
        d->l1[i] = 0.581, d->m1[i] = 2.072, d->J1[i] = 0.13;
        d->l2[i] = 0.620, d->m2[i] = 0.750, d->J2[i] = 0.03;
        d->r[i] = 10, d->Jm[i] = 0.01, d->Km[i] = 3.0, d->Ke[i] = 0.1, d->Ra[i] = 3.0;
    }
    d->counts_per_rev = 100000;
    d->supply = 48.0;
    for (int i = 0; i < 3; i++)
        d->motor_sign[i] = d->encoder_sign[i] = 1;
}

void robot_to_model(const robot_desc_t *d, rrr_model_t *m)
{
    memset(m, 0, sizeof *m);
    for (int i = 0; i < 3; i++) {
        m->O[i][0] = rr_from_double(d->base[i][0]);
        m->O[i][1] = rr_from_double(d->base[i][1]);
        m->alpha[i] = rr_from_double(d->alpha[i]);
        m->cos_alpha[i] = rr_from_double(cos(d->alpha[i]));
        m->sin_alpha[i] = rr_from_double(sin(d->alpha[i]));
        m->l1[i] = rr_from_double(d->l1[i]), m->m1[i] = rr_from_double(d->m1[i]), m->J1[i] = rr_from_double(d->J1[i]);
        m->l2[i] = rr_from_double(d->l2[i]), m->m2[i] = rr_from_double(d->m2[i]), m->J2[i] = rr_from_double(d->J2[i]);
        m->r[i] = rr_from_double(d->r[i]), m->Jm[i] = rr_from_double(d->Jm[i]), m->Km[i] = rr_from_double(d->Km[i]);
        m->Ke[i] = rr_from_double(d->Ke[i]), m->Ra[i] = rr_from_double(d->Ra[i]);
        m->coulomb[i] = rr_from_double(d->coulomb[i]); /* the bound the drive observer allows for */
    }
    m->b = rr_from_double(d->radius);
    m->m3 = rr_from_double(d->m3), m->J3 = rr_from_double(d->J3);
    m->g = rr_from_double(d->gravity);
    /* the paper's thresholds and working mode (model.h) */
    m->sing_min_phiy = rrr_model_paper.sing_min_phiy;
    m->sing_min_ik = rrr_model_paper.sing_min_ik;
    m->det_sign = rrr_model_paper.det_sign;
    rrr_model_derive(m);
    m->source = d->path;
    m->source_hash = d->hash;
}

void robot_to_plant(const robot_desc_t *d, plant_params_t *p)
{
    plant_params_paper(p); /* the simulation's own settings: damping, Baumgarte, no inductance */
    memcpy(p->O, d->base, sizeof p->O);
    p->b = d->radius;
    memcpy(p->alpha, d->alpha, sizeof p->alpha);
    p->m3 = d->m3, p->J3 = d->J3;
    for (int i = 0; i < 3; i++) {
        p->l1[i] = d->l1[i], p->m1[i] = d->m1[i], p->J1[i] = d->J1[i];
        p->l2[i] = d->l2[i], p->m2[i] = d->m2[i], p->J2[i] = d->J2[i];
        p->r[i] = d->r[i], p->Jm[i] = d->Jm[i], p->Km[i] = d->Km[i], p->Ke[i] = d->Ke[i], p->Ra[i] = d->Ra[i];
    }
    p->friction = d->friction;
    memcpy(p->coulomb, d->coulomb, sizeof p->coulomb);
    memcpy(p->backlash, d->backlash, sizeof p->backlash);
    p->g = d->gravity;
    p->stops = d->referenced; /* the plant meets the file's end stops */
    memcpy(p->stop, d->stop, sizeof p->stop);
}

int robot_referencing_check(robot_desc_t *d)
{
    double from[3];
    return home_corner_assembles(d, d->home_pose) && homing_paths_clear(d, from) ? 0 : -1;
}

void robot_to_homing(const robot_desc_t *d, rrr_homing_config_t *h)
{
    rrr_homing_config_default(h);
    h->enabled = d->referenced;
    if (!d->referenced)
        return;
    for (int i = 0; i < 3; i++) {
        h->stop[i][0] = rr_from_double(d->stop[i][0]);
        h->stop[i][1] = rr_from_double(d->stop[i][1]);
        h->home[i] = (uint8_t)d->home[i];
        h->index_angle[i] = rr_from_double(d->index_angle[i]);
        h->home_pose[i] = rr_from_double(d->home_pose[i]);
        h->speed[i] = rr_from_double(d->home_speed[i]);
    }
}

void robot_to_wiring(const robot_desc_t *d, rrr_wiring_t *w)
{
    for (int i = 0; i < 3; i++) {
        w->motor_sign[i] = (int8_t)(d->motor_sign[i] < 0 ? -1 : 1);
        w->encoder_sign[i] = (int8_t)(d->encoder_sign[i] < 0 ? -1 : 1);
    }
}

void robot_to_sim_encoders(const robot_desc_t *d, sim_hal_config_t *c)
{
    for (int i = 0; i < 3; i++) {
        c->motor_sign[i] = d->motor_sign[i];
        c->encoder_sign[i] = d->encoder_sign[i];
    }
    c->has_index = d->referenced;
    if (!d->referenced)
        return;
    for (int i = 0; i < 3; i++) {
        c->index_period[i] = 2 * M_PI / d->r[i];
        /* met from below at its lower end (a min home travels up), from above at its upper end */
        c->index_angle[i] = d->index_angle[i];
        c->index_from_above[i] = d->home[i];
    }
}
