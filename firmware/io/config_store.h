/*
 * config_store.h - the configuration a board keeps across power cycles: gains, the estimator's
 * K and the limits, as a versioned record with a CRC in two flash sectors written in turn. A save
 * erases and writes the sector that does not hold the newest good record, so a power cut at any
 * moment of a save leaves that record intact; a load takes the newest good one. Portable: the
 * flash is three operations the board gives.
 *
 * Record, version 2 (little endian, 112 bytes; every real as an IEEE float32):
 *   0  4  magic "RRRC"          8  4  seq (+1 per save)
 *   4  2  version (2)          12 96  payload: pd Kp[3] Kd[3], pid Kp[3] Kd[3] Ki[3], K[6],
 *   6  2  payload length (96)          u_max, speed_fault, track_err_max
 *   108 4 CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of bytes 0..107
 * Version 1 (124 bytes: a payload of 108, the same reals and then home_counts[3] as int32, its
 * CRC at 120) is read: its gains, K and limits are taken, its home counts are not. Where the
 * joints are is never kept: incremental counters read 0 at every power-up, so a robot on a jig
 * learns its counts from a JIG command (the pose where it stands), a referenced one homes
 * (docs/homing.md); a kept offset would be wrong after any power cycle. Any other version is
 * RRR_STORE_UNKNOWN.
 */
#ifndef RRR_CONFIG_STORE_H
#define RRR_CONFIG_STORE_H

#include <stdint.h>

#include "runtime/runtime.h"

#define RRR_STORE_VERSION 2u
#define RRR_STORE_BYTES 112u    /* a version 2 record, what a save writes */
#define RRR_STORE_V1_BYTES 124u /* a version 1 record, still read */

/* What persists. */
typedef struct {
    rrr_pd_gains_t pd;
    rrr_pid_gains_t pid;
    real_t K[RRR_NY];
    real_t u_max, speed_fault, track_err_max;
} rrr_stored_t;

/* Two sectors of flash: erase one to 0xFF, program bytes into an erased one, read one. Each
 * returns 0 or -1 (the save then fails, the other sector untouched). */
typedef struct {
    void *ctx;
    int (*erase)(void *ctx, int sector);
    int (*program)(void *ctx, int sector, uint32_t offset, const uint8_t *p, uint32_t n);
    const uint8_t *(*read)(void *ctx, int sector);
} rrr_flash_t;

typedef enum {
    RRR_STORE_OK = 0,  /* a good record was loaded */
    RRR_STORE_EMPTY,   /* both sectors erased: a new board, the defaults */
    RRR_STORE_CORRUPT, /* no good record, one at least damaged (bad CRC, magic, length): the defaults */
    RRR_STORE_UNKNOWN, /* no good record, one of another version: the defaults */
} rrr_store_status_t;

/* The newest good record into *out (and its seq); on anything but RRR_STORE_OK *out is left. */
rrr_store_status_t rrr_store_load(const rrr_flash_t *f, rrr_stored_t *out, uint32_t *seq);

/* Write *in as the next record, into the sector that does not hold the newest good one. */
rrr_err_t rrr_store_save(const rrr_flash_t *f, const rrr_stored_t *in);

/* Between a runtime configuration and what persists. */
void rrr_store_from_config(const rrr_config_t *c, rrr_stored_t *s);
void rrr_store_to_config(const rrr_stored_t *s, rrr_config_t *c);

/* CRC-32 (IEEE 802.3) of n bytes, bit by bit (no table: 124 bytes at most, at boot and at a save). */
uint32_t rrr_crc32(const uint8_t *p, uint32_t n);

#endif
