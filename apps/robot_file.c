/* robot_file.c - the robot description file (robot_file.h, robots/README.md), with libyaml. */
#include "robot_file.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "kinematics.h"

typedef struct {
    yaml_document_t *doc;
    char *err;
    unsigned errlen;
    const char *file;
} ctx_t;

static int fail(ctx_t *c, const char *path, const char *fmt, const char *what)
{
    char why[160];
    snprintf(why, sizeof why, fmt, what);
    snprintf(c->err, c->errlen, "%s: %s: %s", c->file, path, why);
    return -1;
}

static yaml_node_t *node(ctx_t *c, int id) { return yaml_document_get_node(c->doc, id); }

/* The value of key in mapping n (NULL when absent). */
static yaml_node_t *get(ctx_t *c, yaml_node_t *n, const char *key)
{
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = node(c, p->key);
        if (k && k->type == YAML_SCALAR_NODE && strcmp((const char *)k->data.scalar.value, key) == 0)
            return node(c, p->value);
    }
    return NULL;
}

/* Mapping n has exactly the keys in keys[] (NULL-terminated). */
static int keys_exactly(ctx_t *c, yaml_node_t *n, const char *path, const char *const keys[])
{
    if (!n || n->type != YAML_MAPPING_NODE)
        return fail(c, path, "%s", "must be a mapping");
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top; p++) {
        yaml_node_t *k = node(c, p->key);
        const char *name = k && k->type == YAML_SCALAR_NODE ? (const char *)k->data.scalar.value : "?";
        int known = 0;
        for (int i = 0; keys[i]; i++)
            known |= strcmp(name, keys[i]) == 0;
        for (yaml_node_pair_t *q = n->data.mapping.pairs.start; q < p; q++) {
            yaml_node_t *kq = node(c, q->key);
            if (kq && kq->type == YAML_SCALAR_NODE && strcmp((const char *)kq->data.scalar.value, name) == 0)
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

enum { ANY, POSITIVE, NONNEG };

static int number(ctx_t *c, yaml_node_t *n, const char *path, int sign, double *out)
{
    if (!n || n->type != YAML_SCALAR_NODE)
        return fail(c, path, "%s", "must be a number");
    const char *s = (const char *)n->data.scalar.value;
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE) {
        if (strcmp(s, ".nan") == 0 || strcmp(s, ".NaN") == 0 || strcmp(s, ".NAN") == 0)
            return fail(c, path, "%s", "must be a finite number, got NaN");
        if (strstr(s, ".inf") || strstr(s, ".Inf") || strstr(s, ".INF"))
            return fail(c, path, "must be a finite number, got %s", s);
        return fail(c, path, "must be a number, got '%s'", s);
    }
    if (!isfinite(v))
        return fail(c, path, "must be a finite number, got %s", s);
    if (sign == POSITIVE && !(v > 0))
        return fail(c, path, "must be positive, got %s", s);
    if (sign == NONNEG && !(v >= 0))
        return fail(c, path, "must not be negative, got %s", s);
    *out = v;
    return 0;
}

static int numbers(ctx_t *c, yaml_node_t *n, const char *path, int count, double *out)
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
        if (number(c, node(c, n->data.sequence.items.start[i]), sub, ANY, &out[i]))
            return -1;
    }
    return 0;
}

/* A per-leg group: one mapping for the three legs, or a list of three mappings. */
static int per_leg(ctx_t *c, yaml_node_t *n, const char *key, const char *const keys[], double *const out[])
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
        if (keys_exactly(c, m, path, keys))
            return -1;
        for (int k = 0; keys[k]; k++) {
            char sub[96];
            snprintf(sub, sizeof sub, "%s.%s", path, keys[k]);
            if (number(c, get(c, m, keys[k]), sub, POSITIVE, &out[k][leg]))
                return -1;
        }
        if (!list && leg == 0)
            for (int k = 0; keys[k]; k++)
                out[k][1] = out[k][2] = out[k][0];
        if (!list)
            break;
    }
    return 0;
}

/* Some pose near the middle of the base assembles in the working mode. */
static int assembles(const robot_desc_t *d)
{
    rrr_model_t m;
    robot_to_model(d, &m);
    const double cx = (d->base[0][0] + d->base[1][0] + d->base[2][0]) / 3;
    const double cy = (d->base[0][1] + d->base[1][1] + d->base[2][1]) / 3;
    double span = 0;
    for (int i = 0; i < 3; i++)
        span = fmax(span, hypot(d->base[i][0] - cx, d->base[i][1] - cy));
    for (int ring = 0; ring <= 6; ring++)
        for (int k = 0; k < (ring ? 12 : 1); k++)
            for (int p = -3; p <= 3; p++) {
                const double a = 2 * M_PI * k / 12, rad = span * ring / 12;
                const real_t x[3] = {rr_from_double(cx + rad * cos(a)), rr_from_double(cy + rad * sin(a)),
                                     rr_from_double(0.15 * p)};
                rrr_ik_t ik;
                if (rrr_kin_ik(&m, x, NULL, NULL, &ik) == RRR_OK)
                    return 1;
            }
    return 0;
}

static int parse(ctx_t *c, robot_desc_t *d)
{
    static const char *const top[] = {"name", "base", "platform", "link1", "link2", "drive",
                                      "friction", "gravity", "encoder", "supply", NULL};
    static const char *const plat[] = {"radius", "joint_angles", "mass", "inertia", NULL};
    static const char *const link[] = {"length", "mass", "inertia", NULL};
    static const char *const drive[] = {"gear_ratio", "rotor_inertia", "torque_constant", "back_emf_constant",
                                        "resistance", NULL};
    static const char *const fric[] = {"viscous", NULL};
    static const char *const enc[] = {"counts_per_rev", NULL};
    yaml_node_t *root = yaml_document_get_root_node(c->doc);
    if (!root)
        return fail(c, "(file)", "%s", "is empty");
    if (keys_exactly(c, root, "(top level)", top))
        return -1;
    yaml_node_t *n = get(c, root, "name");
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.length == 0 || n->data.scalar.length >= sizeof d->name)
        return fail(c, "name", "%s", "must be a text of 1 to 63 characters");
    memcpy(d->name, n->data.scalar.value, n->data.scalar.length + 1);
    yaml_node_t *b = get(c, root, "base");
    if (b->type != YAML_SEQUENCE_NODE || b->data.sequence.items.top - b->data.sequence.items.start != 3)
        return fail(c, "base", "%s", "must be a list of three points [x, y]");
    for (int i = 0; i < 3; i++) {
        char path[32];
        snprintf(path, sizeof path, "base[%d]", i);
        if (numbers(c, node(c, b->data.sequence.items.start[i]), path, 2, d->base[i]))
            return -1;
    }
    yaml_node_t *p = get(c, root, "platform");
    if (keys_exactly(c, p, "platform", plat) || number(c, get(c, p, "radius"), "platform.radius", POSITIVE, &d->radius) ||
        numbers(c, get(c, p, "joint_angles"), "platform.joint_angles", 3, d->alpha) ||
        number(c, get(c, p, "mass"), "platform.mass", POSITIVE, &d->m3) ||
        number(c, get(c, p, "inertia"), "platform.inertia", POSITIVE, &d->J3))
        return -1;
    double *const l1[] = {d->l1, d->m1, d->J1}, *const l2[] = {d->l2, d->m2, d->J2};
    double *const dr[] = {d->r, d->Jm, d->Km, d->Ke, d->Ra};
    if (per_leg(c, get(c, root, "link1"), "link1", link, l1) || per_leg(c, get(c, root, "link2"), "link2", link, l2) ||
        per_leg(c, get(c, root, "drive"), "drive", drive, dr))
        return -1;
    yaml_node_t *f = get(c, root, "friction"), *e = get(c, root, "encoder");
    double cpr;
    if (keys_exactly(c, f, "friction", fric) || number(c, get(c, f, "viscous"), "friction.viscous", NONNEG, &d->friction) ||
        number(c, get(c, root, "gravity"), "gravity", ANY, &d->gravity) || keys_exactly(c, e, "encoder", enc) ||
        number(c, get(c, e, "counts_per_rev"), "encoder.counts_per_rev", POSITIVE, &cpr) ||
        number(c, get(c, root, "supply"), "supply", POSITIVE, &d->supply))
        return -1;
    if (cpr != floor(cpr) || cpr < 4 || cpr > 2147483647.0)
        return fail(c, "encoder.counts_per_rev", "%s", "must be a whole number of counts in [4, 2^31)");
    d->counts_per_rev = (int32_t)cpr;
    if (!assembles(d))
        return fail(c, "base, platform, link1, link2", "%s",
                    "no pose near the middle of the base assembles in the working mode (elbows Delta_s(-1,-1,-1), "
                    "det A < 0, clear of singularities)");
    return 0;
}

int robot_load(const char *path, robot_desc_t *d, char *err, unsigned errlen)
{
    memset(d, 0, sizeof *d);
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    /* the hash of the bytes, then the parse of the same bytes */
    uint32_t h = 2166136261u;
    for (int ch; (ch = fgetc(fp)) != EOF;)
        h = (h ^ (uint32_t)ch) * 16777619u;
    if (ferror(fp)) {
        snprintf(err, errlen, "%s: cannot read", path);
        fclose(fp);
        return -1;
    }
    rewind(fp);
    yaml_parser_t parser;
    yaml_document_t doc;
    yaml_parser_initialize(&parser);
    yaml_parser_set_input_file(&parser, fp);
    int rc = -1;
    if (!yaml_parser_load(&parser, &doc)) {
        snprintf(err, errlen, "%s:%zu:%zu: not YAML: %s", path, parser.problem_mark.line + 1,
                 parser.problem_mark.column + 1, parser.problem ? parser.problem : "parse error");
    } else {
        ctx_t c = {&doc, err, errlen, path};
        rc = parse(&c, d);
        yaml_document_delete(&doc);
    }
    yaml_parser_delete(&parser);
    fclose(fp);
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
    p->g = d->gravity;
}
