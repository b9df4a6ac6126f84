/* lcm_io.c - the host side of telemetry and commands over LCM (lcm_io.h). */
#include "lcm_io.h"

#include <lcm/lcm.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sodium.h>
#include <sys/stat.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rt.h"

enum { ITEM_TELEMETRY, ITEM_STATUS, ITEM_ACK, ITEM_RUN_INFO };

typedef struct {
    int kind;
    union {
        rrr_telemetry_t tel;
        rrr_status_t st;
        rrr_command_ack_t ack;
        rrr_run_info_t info;
    } m;
    char text[512];
    char text2[16];
} item_t;

typedef struct {
    rrr_command_t cmd;
    char scenario[64];
    rrr_auth_t auth;
} cmd_item_t;

#define CMD_RING 64  /* commands between two ticks */
#define STOP_RING 16 /* stops between two ticks; more are coalesced into the strongest, never lost */

struct rrr_lcm {
    lcm_t *lcm;
    int can_receive;
    pthread_t thread;
    atomic_int stop;
    item_t *ring;
    unsigned cap;
    atomic_uint head, tail; /* head: next to write (producer), tail: next to read (consumer) */
    cmd_item_t cmds[CMD_RING];
    atomic_uint chead, ctail;
    cmd_item_t stops[STOP_RING]; /* STOP, DISARM, ESTOP: their own ring, popped first */
    atomic_uint shead, stail;
    atomic_int stop_overflow; /* the strongest stop that found its ring full (0: none) */
    /* stats: written by one side each */
    atomic_ullong pushed, dropped, published, publish_errors, pub_ns_total, pub_ns_max;
    atomic_ullong commands_received, commands_dropped, stops_coalesced;
    uint8_t key[256];
    size_t key_len;                    /* 0: no signed channel */
    atomic_int key_ready;              /* set (release) after key and key_len: the I/O thread reads them after */
    int64_t last_counter;              /* the newest accepted signed command's counter (I/O thread only) */
    char *run_args;                    /* the run info's arguments, whole (any length; owned) */
    char *run_robot, *run_plant_robot; /* its description files' names (owned) */
};

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

void rrr_lcm_frame_to_msg(const rrr_telemetry_frame_t *f, int64_t utime, const double *theta_true, const double *y_true,
                          rrr_telemetry_t *m)
{
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->seq = (int32_t)f->seq;
    m->tick = (int32_t)f->tick;
    m->t = rr_to_double(f->t);
    m->mode = (int8_t)f->mode;
    m->fault = (int8_t)f->fault;
    m->limits = (int8_t)f->limits;
    m->fault_value = rr_to_double(f->fault_value);
    for (int i = 0; i < 3; i++) {
        m->theta[i] = rr_to_double(f->theta[i]);
        m->hal_thetadot[i] = rr_to_double(f->hal_thetadot[i]);
        m->counts[i] = f->counts[i];
        m->thetadot[i] = rr_to_double(f->thetadot[i]);
        m->theta_d[i] = rr_to_double(f->theta_d[i]);
        m->thetadot_d[i] = rr_to_double(f->thetadot_d[i]);
        m->thetaddot_d[i] = rr_to_double(f->thetaddot_d[i]);
        m->x_d[i] = rr_to_double(f->x_d[i]);
        m->u[i] = rr_to_double(f->u[i]);
    }
    m->has_velocity = f->has_velocity;
    m->rad_per_count = rr_to_double(f->rad_per_count);
    for (int k = 0; k < 6; k++) {
        m->yhat[k] = rr_to_double(f->yhat[k]);
        m->yhat_dot[k] = rr_to_double(f->yhat_dot[k]);
        m->phi_res[k] = rr_to_double(f->phi_res[k]);
    }
    m->compute_ns = (int32_t)(f->compute_ns > 0x7fffffffu ? 0x7fffffffu : f->compute_ns);
    if (theta_true && y_true) {
        m->has_truth = 1;
        for (int i = 0; i < 3; i++)
            m->theta_true[i] = theta_true[i];
        for (int k = 0; k < 6; k++)
            m->y_true[k] = y_true[k];
    }
}

/* producer side: reserve the next slot, or NULL when full */
static item_t *reserve(rrr_lcm_t *l)
{
    unsigned h = atomic_load_explicit(&l->head, memory_order_relaxed);
    unsigned t = atomic_load_explicit(&l->tail, memory_order_acquire);
    if (h - t >= l->cap) {
        atomic_fetch_add(&l->dropped, 1);
        return NULL;
    }
    return &l->ring[h & (l->cap - 1)];
}

static void commit(rrr_lcm_t *l)
{
    atomic_fetch_add(&l->pushed, 1);
    atomic_store_explicit(&l->head, atomic_load_explicit(&l->head, memory_order_relaxed) + 1, memory_order_release);
}

int rrr_lcm_push_telemetry(rrr_lcm_t *l, const rrr_telemetry_frame_t *f, int64_t utime, const double *theta_true,
                           const double *y_true)
{
    item_t *it = reserve(l);
    if (!it)
        return -1;
    it->kind = ITEM_TELEMETRY;
    rrr_lcm_frame_to_msg(f, utime, theta_true, y_true, &it->m.tel);
    commit(l);
    return 0;
}

static void copy_text(char *dst, size_t n, const char *src) { snprintf(dst, n, "%s", src ? src : ""); }

int rrr_lcm_push_status(rrr_lcm_t *l, const rrr_status_t *s, const char *fault_text)
{
    item_t *it = reserve(l);
    if (!it)
        return -1;
    it->kind = ITEM_STATUS;
    it->m.st = *s;
    copy_text(it->text, sizeof it->text, fault_text);
    commit(l);
    return 0;
}

int rrr_lcm_push_ack(rrr_lcm_t *l, const rrr_command_ack_t *a, const char *reason)
{
    item_t *it = reserve(l);
    if (!it)
        return -1;
    it->kind = ITEM_ACK;
    it->m.ack = *a;
    copy_text(it->text, sizeof it->text, reason);
    commit(l);
    return 0;
}

int rrr_lcm_push_run_info(rrr_lcm_t *l, const rrr_run_info_t *r, const char *args, const char *real_type)
{
    item_t *it = reserve(l);
    if (!it)
        return -1;
    it->kind = ITEM_RUN_INFO;
    it->m.info = *r;
    /* the arguments, however long: a heap copy the I/O thread publishes (a ring item's text
     * would cut them, and the replay would then rebuild another run) */
    char *copy = strdup(args);
    char *robot = strdup(r->robot ? r->robot : "");
    char *plant = strdup(r->plant_robot ? r->plant_robot : "");
    if (!copy || !robot || !plant) {
        free(copy), free(robot), free(plant);
        return -1;
    }
    free(l->run_args);
    free(l->run_robot);
    free(l->run_plant_robot);
    l->run_args = copy;
    l->run_robot = robot;
    l->run_plant_robot = plant;
    it->text[0] = '\0';
    copy_text(it->text2, sizeof it->text2, real_type);
    commit(l);
    return 0;
}

static void publish_item(rrr_lcm_t *l, item_t *it)
{
    uint64_t t0 = now_ns();
    int rc = -1;
    switch (it->kind) {
    case ITEM_TELEMETRY: rc = rrr_telemetry_t_publish(l->lcm, RRR_CH_TELEMETRY, &it->m.tel); break;
    case ITEM_STATUS:
        it->m.st.fault_text = it->text;
        rc = rrr_status_t_publish(l->lcm, RRR_CH_STATUS, &it->m.st);
        break;
    case ITEM_ACK:
        it->m.ack.reason = it->text;
        rc = rrr_command_ack_t_publish(l->lcm, RRR_CH_ACK, &it->m.ack);
        break;
    case ITEM_RUN_INFO:
        it->m.info.real_type = it->text2;
        it->m.info.args = l->run_args ? l->run_args : it->text;
        it->m.info.robot = l->run_robot ? l->run_robot : it->text;
        it->m.info.plant_robot = l->run_plant_robot ? l->run_plant_robot : it->text;
        rc = rrr_run_info_t_publish(l->lcm, RRR_CH_RUN_INFO, &it->m.info);
        break;
    }
    uint64_t dt = now_ns() - t0;
    atomic_fetch_add(&l->pub_ns_total, dt);
    if (dt > atomic_load(&l->pub_ns_max))
        atomic_store(&l->pub_ns_max, dt);
    if (rc == 0)
        atomic_fetch_add(&l->published, 1);
    else
        atomic_fetch_add(&l->publish_errors, 1);
}

int rrr_lcm_command_wellformed(const uint8_t *d, size_t n)
{
    /* fingerprint 8, utime 8, seq 4, type 1, law 1, pose 24, move_time 8, kp kd ki 72, circle 32 */
    const size_t fixed = 8 + 8 + 4 + 1 + 1 + 24 + 8 + 72 + 32;
    if (n < fixed + 4)
        return 0;
    const uint32_t len = ((uint32_t)d[fixed] << 24) | ((uint32_t)d[fixed + 1] << 16) | ((uint32_t)d[fixed + 2] << 8) |
                         (uint32_t)d[fixed + 3];
    return len >= 1 && len <= 4096 && fixed + 4 + len == n && d[n - 1] == 0;
}

int rrr_lcm_is_stop(int type)
{
    return type == RRR_COMMAND_T_STOP || type == RRR_COMMAND_T_DISARM || type == RRR_COMMAND_T_ESTOP;
}

/* How strong a stop is, to coalesce several into one: ESTOP > DISARM > STOP. */
static int stop_strength(int type)
{
    return type == RRR_COMMAND_T_ESTOP ? 3 : type == RRR_COMMAND_T_DISARM ? 2 : type == RRR_COMMAND_T_STOP ? 1 : 0;
}

/* Push into a single-producer ring of cap slots: the slot, or NULL when full. */
static cmd_item_t *ring_slot(cmd_item_t *ring, unsigned cap, atomic_uint *head, atomic_uint *tail)
{
    unsigned h = atomic_load_explicit(head, memory_order_relaxed);
    unsigned t = atomic_load_explicit(tail, memory_order_acquire);
    return h - t >= cap ? NULL : &ring[h % cap];
}

/* Queue one command (data: an encoded rrr.command_t) with what is known of its
 * authenticity; one that does not decode is still answered (malformed). A stop goes to its own
 * ring, which ordinary commands cannot fill; when even that is full, the strongest stop waiting
 * is kept in stop_overflow, so a stop is never lost. */
static void enqueue(rrr_lcm_t *l, const uint8_t *data, size_t size, rrr_auth_t auth)
{
    rrr_command_t msg;
    memset(&msg, 0, sizeof msg);
    int ok = rrr_lcm_command_wellformed(data, size) && rrr_command_t_decode(data, 0, (int)size, &msg) >= 0;
    atomic_fetch_add(&l->commands_received, 1);
    const int stop = ok && rrr_lcm_is_stop(msg.type);
    atomic_uint *head = stop ? &l->shead : &l->chead;
    cmd_item_t *c = stop ? ring_slot(l->stops, STOP_RING, &l->shead, &l->stail)
                         : ring_slot(l->cmds, CMD_RING, &l->chead, &l->ctail);
    if (!c) {
        if (stop) {
            atomic_fetch_add(&l->stops_coalesced, 1);
            int want = msg.type, have = atomic_load(&l->stop_overflow);
            while (stop_strength(want) > stop_strength(have) &&
                   !atomic_compare_exchange_weak(&l->stop_overflow, &have, want)) {
            }
        } else {
            atomic_fetch_add(&l->commands_dropped, 1);
        }
        if (ok)
            rrr_command_t_decode_cleanup(&msg);
        return;
    }
    if (ok) {
        c->cmd = msg;
        copy_text(c->scenario, sizeof c->scenario, msg.scenario);
        rrr_command_t_decode_cleanup(&msg);
    } else {
        memset(&c->cmd, 0, sizeof c->cmd);
        c->cmd.type = RRR_LCM_MALFORMED;
        c->cmd.seq = -1;
        c->scenario[0] = '\0';
    }
    c->cmd.scenario = c->scenario;
    c->auth = auth;
    atomic_store_explicit(head, atomic_load_explicit(head, memory_order_relaxed) + 1, memory_order_release);
}

/* The signed channel: fingerprint 8, counter 8, len 4, payload len, tag 32, checked by hand
 * before anything is decoded (lcm-gen's decoder trusts len). */
static void receive_signed(rrr_lcm_t *l, const uint8_t *d, size_t n)
{
    if (n < 8 + 8 + 4 + 32) {
        enqueue(l, d, 0, RRR_AUTH_BAD_TAG);
        return;
    }
    const uint32_t len = ((uint32_t)d[16] << 24) | ((uint32_t)d[17] << 16) | ((uint32_t)d[18] << 8) | d[19];
    if ((size_t)len != n - (8 + 8 + 4 + 32)) {
        enqueue(l, d, 0, RRR_AUTH_BAD_TAG);
        return;
    }
    const uint8_t *counter_be = d + 8, *payload = d + 20, *tag = d + 20 + len;
    int64_t counter = 0;
    for (int k = 0; k < 8; k++)
        counter = (int64_t)((uint64_t)counter << 8 | counter_be[k]);
    /* HMAC-SHA256(key, "rrr-cmd-v1" || counter || payload), compared in constant time */
    uint8_t mac[crypto_auth_hmacsha256_BYTES];
    crypto_auth_hmacsha256_state st;
    const int ready = atomic_load_explicit(&l->key_ready, memory_order_acquire);
    crypto_auth_hmacsha256_init(&st, l->key, ready ? l->key_len : 0);
    crypto_auth_hmacsha256_update(&st, (const uint8_t *)"rrr-cmd-v1", 10);
    crypto_auth_hmacsha256_update(&st, counter_be, 8);
    crypto_auth_hmacsha256_update(&st, payload, len);
    crypto_auth_hmacsha256_final(&st, mac);
    rrr_auth_t auth = RRR_AUTH_OK;
    if (!atomic_load_explicit(&l->key_ready, memory_order_acquire) || sodium_memcmp(mac, tag, sizeof mac) != 0)
        auth = RRR_AUTH_BAD_TAG;
    else if (counter <= l->last_counter)
        auth = RRR_AUTH_REPLAYED;
    else if (counter > rrr_lcm_wall_us() + RRR_LCM_COUNTER_AHEAD_US)
        auth = RRR_AUTH_AHEAD; /* never advances last_counter: cannot lock correct senders out */
    else
        l->last_counter = counter;
    enqueue(l, payload, len, auth);
}

int64_t rrr_lcm_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

void rrr_lcm_receive(rrr_lcm_t *l, const char *channel, const uint8_t *data, size_t n)
{
    if (strcmp(channel, RRR_CH_COMMAND_SIGNED) == 0)
        receive_signed(l, data, n);
    else
        enqueue(l, data, n, RRR_AUTH_NONE);
}

static void on_command_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    rrr_lcm_receive(user, channel, rbuf->data, rbuf->data_size);
}

int rrr_lcm_load_key(const char *path, uint8_t *key, size_t cap, char *err, size_t errlen)
{
    struct stat sb;
    if (stat(path, &sb) != 0) {
        snprintf(err, errlen, "%s: cannot read the key file", path);
        return -1;
    }
    if (sb.st_mode & 077) {
        snprintf(err, errlen, "%s: the key file is readable by others (mode %03o): chmod 600 it", path,
                 (unsigned)(sb.st_mode & 0777));
        return -1;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open the key file", path);
        return -1;
    }
    size_t n = fread(key, 1, cap, f);
    int more = fgetc(f) != EOF;
    fclose(f);
    if (more || n < 32) {
        snprintf(err, errlen, "%s: a key must be 32 to %zu bytes", path, cap);
        return -1;
    }
    return (int)n;
}

void rrr_lcm_set_key(rrr_lcm_t *l, const uint8_t *key, size_t len, int64_t not_before_us)
{
    memcpy(l->key, key, len);
    l->key_len = len;
    l->last_counter = not_before_us;
    atomic_store_explicit(&l->key_ready, 1, memory_order_release);
}

static int ring_pop(cmd_item_t *ring, unsigned cap, atomic_uint *head, atomic_uint *tail, rrr_command_t *cmd,
                    char *scen, size_t scen_len, rrr_auth_t *auth)
{
    unsigned t = atomic_load_explicit(tail, memory_order_relaxed);
    unsigned h = atomic_load_explicit(head, memory_order_acquire);
    if (t == h)
        return 0;
    cmd_item_t *c = &ring[t % cap];
    *cmd = c->cmd;
    copy_text(scen, scen_len, c->scenario);
    cmd->scenario = scen;
    if (auth)
        *auth = c->auth;
    atomic_store_explicit(tail, t + 1, memory_order_release);
    return 1;
}

int rrr_lcm_pop_command(rrr_lcm_t *l, rrr_command_t *cmd, char *scen, size_t scen_len, rrr_auth_t *auth)
{
    if (ring_pop(l->stops, STOP_RING, &l->shead, &l->stail, cmd, scen, scen_len, auth))
        return 1;
    const int over = atomic_exchange(&l->stop_overflow, 0);
    if (over) { /* the strongest of the stops that found their ring full: obeyed, answered with seq -1 */
        memset(cmd, 0, sizeof *cmd);
        cmd->type = (int8_t)over;
        cmd->seq = -1;
        if (scen_len)
            scen[0] = '\0';
        cmd->scenario = scen;
        if (auth)
            *auth = RRR_AUTH_NONE;
        return 1;
    }
    return ring_pop(l->cmds, CMD_RING, &l->chead, &l->ctail, cmd, scen, scen_len, auth);
}

static void *io_thread(void *arg)
{
    rrr_lcm_t *l = arg;
    for (;;) {
        unsigned t = atomic_load_explicit(&l->tail, memory_order_relaxed);
        unsigned h = atomic_load_explicit(&l->head, memory_order_acquire);
        while (t != h) {
            publish_item(l, &l->ring[t & (l->cap - 1)]);
            t++;
            atomic_store_explicit(&l->tail, t, memory_order_release);
        }
        if (atomic_load(&l->stop) && t == atomic_load_explicit(&l->head, memory_order_acquire))
            break;
        if (l->can_receive) {
            /* everything already received, then wait up to 1 ms: a flood is drained as fast as
             * it arrives, so LCM's own receive buffer does not fill (and drop a stop) */
            for (int k = 0; k < 1024 && lcm_handle_timeout(l->lcm, k == 0 ? 1 : 0) > 0; k++) {
            }
        } else {
            struct timespec ts = {0, 200000};
            nanosleep(&ts, NULL);
        }
    }
    return NULL;
}

rrr_lcm_t *rrr_lcm_open(const char *url, unsigned queue_len, char *err, size_t errlen)
{
    if (sodium_init() < 0) {
        snprintf(err, errlen, "libsodium failed to initialise");
        return NULL;
    }
    if (queue_len < 2 || (queue_len & (queue_len - 1))) {
        snprintf(err, errlen, "queue length %u is not a power of two", queue_len);
        return NULL;
    }
    rrr_lcm_t *l = calloc(1, sizeof *l);
    if (!l || !(l->ring = calloc(queue_len, sizeof(item_t)))) {
        free(l);
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    l->cap = queue_len;
    const char *u = (url && strcmp(url, "default") != 0) ? url : NULL;
    l->lcm = lcm_create(u);
    if (!l->lcm) {
        snprintf(err, errlen, "cannot open LCM on '%s'", u ? u : "(default URL)");
        free(l->ring);
        free(l);
        return NULL;
    }
    l->can_receive = !(u && strncmp(u, "file://", 7) == 0);
    if (l->can_receive) {
        lcm_subscribe(l->lcm, RRR_CH_COMMAND, on_command_raw, l);
        lcm_subscribe(l->lcm, RRR_CH_COMMAND_SIGNED, on_command_raw, l);
    }
    /* the I/O thread runs below the loop: one SCHED_FIFO step under a real-time caller, else the
     * default scheduler (never the caller's priority by inheritance) */
    pthread_attr_t attr;
    struct sched_param sp = {.sched_priority = rt_helper_priority()};
    int te = pthread_attr_init(&attr);
    if (te == 0)
        te = pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    if (te == 0)
        te = pthread_attr_setschedpolicy(&attr, sp.sched_priority > 0 ? SCHED_FIFO : SCHED_OTHER);
    if (te == 0)
        te = pthread_attr_setschedparam(&attr, &sp);
    /* SIGINT and SIGTERM go to the loop's thread, which ends the run at a tick boundary: the I/O
     * thread starts with them blocked (it inherits the mask), and the caller's mask is restored */
    sigset_t stops, old;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    const int masked = pthread_sigmask(SIG_BLOCK, &stops, &old) == 0;
    if (te == 0)
        te = pthread_create(&l->thread, &attr, io_thread, l);
    if (masked)
        pthread_sigmask(SIG_SETMASK, &old, NULL);
    pthread_attr_destroy(&attr);
    if (te != 0) {
        snprintf(err, errlen, "cannot start the LCM I/O thread");
        lcm_destroy(l->lcm);
        free(l->ring);
        free(l);
        return NULL;
    }
    return l;
}

void rrr_lcm_stats(const rrr_lcm_t *l, rrr_lcm_stats_t *o)
{
    rrr_lcm_t *m = (rrr_lcm_t *)l;
    o->pushed = atomic_load(&m->pushed);
    o->dropped = atomic_load(&m->dropped);
    o->published = atomic_load(&m->published);
    o->publish_errors = atomic_load(&m->publish_errors);
    o->publish_ns_total = atomic_load(&m->pub_ns_total);
    o->publish_ns_max = atomic_load(&m->pub_ns_max);
    o->commands_received = atomic_load(&m->commands_received);
    o->commands_dropped = atomic_load(&m->commands_dropped);
    o->stops_coalesced = atomic_load(&m->stops_coalesced);
}

void rrr_lcm_close(rrr_lcm_t *l, rrr_lcm_stats_t *final)
{
    if (!l)
        return;
    atomic_store(&l->stop, 1);
    pthread_join(l->thread, NULL);
    if (final)
        rrr_lcm_stats(l, final);
    lcm_destroy(l->lcm);
    free(l->run_args);
    free(l->run_robot);
    free(l->run_plant_robot);
    free(l->ring);
    free(l);
}
