/* config_store: the record, its CRC, and a power cut at every single step of a save (an erase
 * cut half way leaves garbage, a program cut leaves the words before it and a damaged one):
 * the board always loads the last or the new configuration, never garbage, never nothing. */
#include <string.h>
#include "support.h"
#include "io/config_store.h"

#define SECTOR 256
typedef struct {
    uint8_t mem[2][SECTOR];
    long budget; /* operations left before the power goes (< 0: no limit) */
    int cut;     /* the power went */
    uint32_t rng;
} ramflash_t;

static uint8_t noise(ramflash_t *f)
{
    f->rng = f->rng * 1664525u + 1013904223u;
    return (uint8_t)(f->rng >> 24);
}

/* one step of the flash's work: 0 when it runs, -1 when the power went before it */
static int step(ramflash_t *f)
{
    if (f->cut)
        return -1;
    if (f->budget == 0) {
        f->cut = 1;
        return -1;
    }
    if (f->budget > 0)
        f->budget--;
    return 0;
}

static int r_erase(void *ctx, int s)
{
    ramflash_t *f = ctx;
    if (step(f)) {
        if (!f->cut || f->budget != 0)
            return -1;
        for (int i = 0; i < SECTOR / 2; i++) /* cut half way: half erased, half garbage */
            f->mem[s][i] = 0xFF;
        for (int i = SECTOR / 2; i < SECTOR; i++)
            f->mem[s][i] &= noise(f);
        return -1;
    }
    memset(f->mem[s], 0xFF, SECTOR);
    return 0;
}

static int r_program(void *ctx, int s, uint32_t off, const uint8_t *p, uint32_t n)
{
    ramflash_t *f = ctx;
    for (uint32_t w = 0; w < n; w += 4) { /* a word at a time, as the F4 programs with PSIZE x32 */
        if (step(f)) {
            for (uint32_t k = w; k < w + 4 && k < n; k++)
                f->mem[s][off + k] &= (uint8_t)(p[k] | noise(f)); /* the word under way: bits half set */
            return -1;
        }
        for (uint32_t k = w; k < w + 4 && k < n; k++)
            f->mem[s][off + k] &= p[k]; /* programming clears bits only */
    }
    return 0;
}

static const uint8_t *r_read(void *ctx, int s) { return ((ramflash_t *)ctx)->mem[s]; }

static rrr_flash_t bind(ramflash_t *f)
{
    rrr_flash_t x = {f, r_erase, r_program, r_read};
    return x;
}

static void fresh(ramflash_t *f)
{
    memset(f, 0, sizeof *f);
    memset(f->mem, 0xFF, sizeof f->mem);
    f->budget = -1;
    f->rng = 12345;
}

static rrr_stored_t config_n(int n)
{
    rrr_config_t c;
    rrr_config_default(&c);
    c.pd.Kp[0] = rr_from_double(900.0 + n);
    c.est.K[2] = rr_from_double(100.0 + n);
    rrr_stored_t s;
    rrr_store_from_config(&c, &s);
    return s;
}

/* the fields config_n varies, and one it keeps */
static int same(const rrr_stored_t *a, const rrr_stored_t *b)
{
    return rr_to_double(a->pd.Kp[0]) == rr_to_double(b->pd.Kp[0]) && rr_to_double(a->K[2]) == rr_to_double(b->K[2]) &&
           rr_to_double(a->u_max) == rr_to_double(b->u_max);
}

/* Empty flash, a first save, a second, and a damaged newest copy: the older one is loaded. */
static void test_empty_round_trip_damage(void **st)
{
    (void)st;
    ramflash_t f;
    fresh(&f);
    rrr_flash_t x = bind(&f);
    rrr_stored_t out;
    uint32_t seq = 0;
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_EMPTY);
    const rrr_stored_t a = config_n(1), b = config_n(2);
    assert_int_equal(rrr_store_save(&x, &a), RRR_OK);
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 1);
    assert_true(same(&out, &a));
    assert_int_equal(rrr_store_save(&x, &b), RRR_OK);
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 2);
    assert_true(same(&out, &b));
    const int newest_sector = f.mem[1][8] == 2 ? 1 : 0; /* seq's low byte */
    f.mem[newest_sector][40] ^= 0x10;                   /* one bit of the newest copy */
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 1);
    assert_true(same(&out, &a));
    f.mem[1 - newest_sector][8] ^= 0x01; /* and the older: nothing good left */
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_CORRUPT);
}

/* A record of another version (and none good): its own reason, the defaults. Its CRC must match
 * at its stated length; one that does not is damage. */
static void test_unknown_version(void **st)
{
    (void)st;
    ramflash_t f;
    fresh(&f);
    rrr_flash_t x = bind(&f);
    const rrr_stored_t a = config_n(3);
    assert_int_equal(rrr_store_save(&x, &a), RRR_OK);
    const int s = f.mem[0][0] == 0xFF ? 1 : 0;
    f.mem[s][4] = 3; /* version 3, and a CRC that matches it */
    const uint32_t c = rrr_crc32(f.mem[s], 108);
    for (int k = 0; k < 4; k++)
        f.mem[s][108 + k] = (uint8_t)(c >> (8 * k));
    rrr_stored_t out;
    uint32_t seq;
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_UNKNOWN);
    f.mem[s][20] ^= 0x04; /* damaged: no longer its CRC */
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_CORRUPT);
}

/* A version 1 record (124 bytes: the same reals, then the home counts, its CRC at 120), as a
 * board saved it before version 2: its gains, K and limits are loaded, its home counts are not
 * (where the joints are is never kept), and the next save writes version 2 beside it. */
static void put_le(uint8_t *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        p[k] = (uint8_t)(v >> (8 * k));
}
static void test_version_1_is_read_without_home_counts(void **st)
{
    (void)st;
    ramflash_t f;
    fresh(&f);
    rrr_flash_t x = bind(&f);
    const rrr_stored_t a = config_n(7), b = config_n(8);
    assert_int_equal(rrr_store_save(&x, &a), RRR_OK); /* version 2, made version 1 below */
    const int s = f.mem[0][0] == 0xFF ? 1 : 0;
    assert_int_equal(f.mem[s][4], 2);
    assert_int_equal(f.mem[s][6], 96);
    f.mem[s][4] = 1, f.mem[s][6] = 108;
    const int32_t home[3] = {-5, 70000, -2147483000};
    for (int i = 0; i < 3; i++)
        put_le(&f.mem[s][108 + 4 * i], (uint32_t)home[i]);
    put_le(&f.mem[s][120], rrr_crc32(f.mem[s], 120));
    rrr_stored_t out;
    uint32_t seq = 0;
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 1);
    assert_true(same(&out, &a));
    f.mem[s][6] = 96; /* a version 1 header with version 2's length: damage */
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_CORRUPT);
    f.mem[s][6] = 108;
    assert_int_equal(rrr_store_save(&x, &b), RRR_OK);
    assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
    assert_int_equal(seq, 2);
    assert_true(same(&out, &b));
    assert_int_equal(f.mem[1 - s][4], 2); /* the new record is version 2, the old one kept */
    assert_int_equal(f.mem[s][4], 1);
}

/* Count the steps of one save, then cut the power before each of them in turn (and after the
 * last): after every cut the board loads the previous configuration or the new one, whole. */
static void test_power_cut_at_every_step(void **st)
{
    (void)st;
    const rrr_stored_t a = config_n(4), b = config_n(5), c = config_n(6);
    ramflash_t f;
    fresh(&f);
    rrr_flash_t x = bind(&f);
    assert_int_equal(rrr_store_save(&x, &a), RRR_OK);
    assert_int_equal(rrr_store_save(&x, &b), RRR_OK); /* both sectors hold a record */
    ramflash_t base = f;
    f.budget = 1000000;
    assert_int_equal(rrr_store_save(&x, &c), RRR_OK);
    const long steps = 1000000 - f.budget;
    assert_true(steps == 1 + RRR_STORE_BYTES / 4); /* one erase, 28 words */
    int old = 0, new_ = 0;
    for (long cut = 0; cut <= steps; cut++) {
        f = base;
        f.budget = cut;
        f.rng = (uint32_t)(7919 * cut + 1);
        const rrr_err_t e = rrr_store_save(&x, &c);
        assert_true(cut == steps ? e == RRR_OK : e != RRR_OK);
        rrr_stored_t out;
        uint32_t seq;
        f.budget = -1, f.cut = 0; /* power back: the board boots */
        assert_int_equal(rrr_store_load(&x, &out, &seq), RRR_STORE_OK);
        if (same(&out, &c))
            new_++, assert_int_equal(seq, 3);
        else if (same(&out, &b))
            old++, assert_int_equal(seq, 2);
        else
            fail_msg("cut before step %ld: neither the last nor the new configuration", cut);
    }
    print_message("power cut before each of the %ld steps of a save and after it: %d boots with the last "
                  "configuration, %d with the new\n",
                  steps, old, new_);
    assert_int_equal(new_, 1);
    assert_int_equal(old, (int)steps);
}

/* A configuration through the record comes back as it went (to float32's rounding). */
static void test_config_round_trip(void **st)
{
    (void)st;
    rrr_config_t c, d;
    rrr_config_default(&c);
    rrr_config_default(&d);
    c.pid.Ki[1] = rr_from_double(123.25);
    c.u_max = rr_from_double(20.5);
    ramflash_t f;
    fresh(&f);
    rrr_flash_t x = bind(&f);
    rrr_stored_t s, out;
    rrr_store_from_config(&c, &s);
    assert_int_equal(rrr_store_save(&x, &s), RRR_OK);
    assert_int_equal(rrr_store_load(&x, &out, NULL), RRR_STORE_OK);
    rrr_store_to_config(&out, &d);
    assert_near(d.pid.Ki[1], 123.25, TOL3(0, 0, STEPS(1)));
    assert_near(d.u_max, 20.5, TOL3(0, 0, STEPS(1)));
    assert_near(d.pd.Kp[2], rr_to_double(c.pd.Kp[2]), TOL3(1e-4, 0, STEPS(1)));
    assert_int_equal(rrr_config_check(&d), RRR_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_empty_round_trip_damage),
        cmocka_unit_test(test_unknown_version),
        cmocka_unit_test(test_version_1_is_read_without_home_counts),
        cmocka_unit_test(test_power_cut_at_every_step),
        cmocka_unit_test(test_config_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
