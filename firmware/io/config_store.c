/* config_store.c - the configuration a board keeps across power cycles, in two flash sectors (config_store.h). */
#include "io/config_store.h"

#define MAGIC 0x43525252u /* "RRRC" little endian */
#define PAYLOAD 96u       /* version 2: the reals */
#define PAYLOAD_V1 108u   /* version 1: the reals, then home_counts[3], which a load skips */

uint32_t rrr_crc32(const uint8_t *p, uint32_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (uint32_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

static void put32(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}
static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* a real as the bits of an IEEE float32 (a union: the defined way to reinterpret in C11) */
static uint32_t real_bits(real_t v)
{
    union {
        float f;
        uint32_t u;
    } x;
    x.f = (float)rr_to_double(v);
    return x.u;
}
static real_t bits_real(uint32_t u)
{
    union {
        float f;
        uint32_t u;
    } x;
    x.u = u;
    return rr_from_double((double)x.f);
}

/* the payload's reals in their order, as pointers into *s */
static int reals(rrr_stored_t *s, real_t *r[24])
{
    int n = 0;
    for (int i = 0; i < RRR_NLEG; i++)
        r[n++] = &s->pd.Kp[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[n++] = &s->pd.Kd[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[n++] = &s->pid.Kp[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[n++] = &s->pid.Kd[i];
    for (int i = 0; i < RRR_NLEG; i++)
        r[n++] = &s->pid.Ki[i];
    for (int k = 0; k < RRR_NY; k++)
        r[n++] = &s->K[k];
    r[n++] = &s->u_max;
    r[n++] = &s->speed_fault;
    r[n++] = &s->track_err_max;
    return n;
}

static void encode(const rrr_stored_t *in, uint32_t seq, uint8_t out[RRR_STORE_BYTES])
{
    rrr_stored_t s = *in;
    real_t *r[24];
    const int n = reals(&s, r);
    put32(out, MAGIC);
    out[4] = (uint8_t)RRR_STORE_VERSION, out[5] = 0;
    out[6] = (uint8_t)PAYLOAD, out[7] = 0;
    put32(out + 8, seq);
    for (int k = 0; k < n; k++)
        put32(out + 12 + 4 * k, real_bits(*r[k]));
    put32(out + 12 + PAYLOAD, rrr_crc32(out, 12 + PAYLOAD));
}

/* one sector: RRR_STORE_OK with the record decoded (version 2, or 1 without its home counts),
 * or why not. The version and the length say where the CRC is; a length that is not the
 * version's is damage. */
static rrr_store_status_t decode(const uint8_t *p, rrr_stored_t *out, uint32_t *seq)
{
    int erased = 1;
    for (uint32_t i = 0; i < RRR_STORE_V1_BYTES; i++)
        erased &= p[i] == 0xFFu;
    if (erased)
        return RRR_STORE_EMPTY;
    if (get32(p) != MAGIC)
        return RRR_STORE_CORRUPT;
    const uint32_t version = (uint32_t)(p[4] | (p[5] << 8)), len = (uint32_t)(p[6] | (p[7] << 8));
    const int known = version == RRR_STORE_VERSION || version == 1u;
    /* a known version's own length; another's at most the longest read here (its CRC must
       match at its length: a damaged record is not taken for a newer one) */
    if (known ? len != (version == 1u ? PAYLOAD_V1 : PAYLOAD) : len > PAYLOAD_V1 || (len & 3u))
        return RRR_STORE_CORRUPT;
    if (get32(p + 12 + len) != rrr_crc32(p, 12 + len))
        return RRR_STORE_CORRUPT;
    if (!known)
        return RRR_STORE_UNKNOWN;
    real_t *r[24];
    const int n = reals(out, r);
    for (int k = 0; k < n; k++)
        *r[k] = bits_real(get32(p + 12 + 4 * k));
    *seq = get32(p + 8);
    return RRR_STORE_OK;
}

/* the sector holding the newest good record (-1: none), its record, and the worst reason seen */
static int newest(const rrr_flash_t *f, rrr_stored_t *rec, uint32_t *seq, rrr_store_status_t *why)
{
    int best = -1;
    *why = RRR_STORE_EMPTY;
    for (int s = 0; s < 2; s++) {
        rrr_stored_t r;
        uint32_t q = 0;
        const rrr_store_status_t st = decode(f->read(f->ctx, s), &r, &q);
        if (st == RRR_STORE_OK) {
            if (best < 0 || (int32_t)(q - *seq) > 0) { /* wrap-safe: the later save */
                best = s;
                *rec = r;
                *seq = q;
            }
        } else if (st > *why) {
            *why = st;
        }
    }
    return best;
}

rrr_store_status_t rrr_store_load(const rrr_flash_t *f, rrr_stored_t *out, uint32_t *seq)
{
    rrr_stored_t r;
    uint32_t q = 0;
    rrr_store_status_t why;
    if (newest(f, &r, &q, &why) < 0)
        return why;
    *out = r;
    if (seq)
        *seq = q;
    return RRR_STORE_OK;
}

rrr_err_t rrr_store_save(const rrr_flash_t *f, const rrr_stored_t *in)
{
    rrr_stored_t r;
    uint32_t q = 0;
    rrr_store_status_t why;
    const int cur = newest(f, &r, &q, &why);
    const int target = cur == 0 ? 1 : 0; /* never the sector with the newest good record */
    uint8_t bytes[RRR_STORE_BYTES];
    encode(in, cur < 0 ? 1u : q + 1u, bytes);
    if (f->erase(f->ctx, target) != 0 || f->program(f->ctx, target, 0, bytes, RRR_STORE_BYTES) != 0)
        return RRR_E_HAL;
    const uint8_t *back = f->read(f->ctx, target); /* verified as read back */
    for (uint32_t i = 0; i < RRR_STORE_BYTES; i++)
        if (back[i] != bytes[i])
            return RRR_E_HAL;
    return RRR_OK;
}

void rrr_store_from_config(const rrr_config_t *c, rrr_stored_t *s)
{
    s->pd = c->pd;
    s->pid = c->pid;
    for (int k = 0; k < RRR_NY; k++)
        s->K[k] = c->est.K[k];
    s->u_max = c->u_max;
    s->speed_fault = c->speed_fault;
    s->track_err_max = c->track_err_max;
}

void rrr_store_to_config(const rrr_stored_t *s, rrr_config_t *c)
{
    c->pd = s->pd;
    c->pid = s->pid;
    for (int k = 0; k < RRR_NY; k++)
        c->est.K[k] = s->K[k];
    c->u_max = s->u_max;
    c->speed_fault = s->speed_fault;
    c->track_err_max = s->track_err_max;
}
