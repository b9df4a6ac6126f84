/*
 * cli.h - what every host program does at its edges, written once.
 *
 * Numbers: parsed whole (no empty field, no trailing text, no leading blank, no NUL), finite,
 * and range-checked against what they mean; a refusal is one line on stderr that names the
 * option, the value and what was expected, and the caller exits 2 before writing anything.
 * Output files: written to a temporary file in the same folder and renamed into place only
 * when complete and flushed to the file system; a path that names a directory, a symlink or a
 * special file is refused; a write error (disk full) is an error that says how much was
 * written. Input files: regular files only (unless the caller allows otherwise), read line by
 * line with a stated bound (a longer line or a NUL byte is an error, never a spin).
 */
#ifndef RRR_CLI_H
#define RRR_CLI_H

#include <stddef.h>
#include <stdio.h>

/* The program's name in every message ("rrr-sim: ..."). */
void cli_set_program(const char *name);
const char *cli_program(void);

/* Messages off (a fuzzer calls the readers millions of times). */
void cli_set_quiet(int quiet);

/* "<program>: <message>\n" on stderr; returns 2 (the exit status of a refused input). */
int cli_fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* A finite number in [lo, hi]. 0, or 2 after a message naming opt and what was expected
 * (what: "a duration [s]", say). */
int cli_number(const char *opt, const char *s, double lo, double hi, const char *what, double *out);

/* A whole number in [lo, hi], decimal digits only (no sign, no exponent). 0 or 2. */
int cli_whole(const char *opt, const char *s, unsigned long long lo, unsigned long long hi, unsigned long long *out);

/* "a,b,c": exactly n finite numbers in [lo, hi] (or one, repeated n times, when allow_one); an
 * empty field is an error. 0 or 2. */
int cli_list(const char *opt, const char *s, int n, int allow_one, double lo, double hi, const char *what, double *out);

/* A number field of a data line: the same rules as cli_number without the message. 0 or -1. */
int cli_parse_double(const char *s, size_t len, double *out);

/* A program's own options taken out of argv; the others go on, in order, to rest (argc + 1
 * entries: rest[0] = prog, NULL at the end) for another parser. own: the names that take a
 * value, flags: those that take none (NULL-terminated lists). Each of the program's options
 * goes to take(user, name, value) (value NULL for a flag), which returns 0 or 2. 0, or 2 after
 * a message (an option without its value). */
int cli_take_own(int argc, char **argv, const char *prog, const char *const *own, const char *const *flags,
                 int (*take)(void *user, const char *name, const char *value), void *user, char **rest, int *nrest);

/* ---- ending a run by a signal ---- */
/* SIGINT and SIGTERM end the run instead of the process: the loop sees cli_stop_requested() at its
 * next tick boundary, ends there, and the program writes its summary and completes its files. A
 * second signal of either kind ends the process at once (the handler is reset by the first). */
void cli_stop_on_signals(void);
/* The signal that asked the run to end (SIGINT, SIGTERM), or 0. Async-signal-safe to poll. */
int cli_stop_requested(void);
/* "SIGINT", "SIGTERM" (or "a signal"). */
const char *cli_signal_name(int sig);

/* ---- output files ---- */
typedef struct {
    char path[4096], tmp[4096];
    FILE *f;
} cli_out_t;

/* Open a temporary file beside path for writing (opt names the option in messages). Refused:
 * an existing directory, symlink or special file at path, a folder that does not exist. 0 or 2. */
int cli_out_open(cli_out_t *o, const char *opt, const char *path);

/* Flush, sync and rename into place. 0, or 2 after a message with the bytes written (the
 * temporary file is removed). */
int cli_out_commit(cli_out_t *o, const char *opt);

/* Remove the temporary file (a refused or failed run leaves nothing). */
void cli_out_abort(cli_out_t *o);

/* Check a path for writing without opening it (for outputs written by a library, such as an LCM
 * file:// log): refused as cli_out_open refuses. 0 or 2. */
int cli_out_check(const char *opt, const char *path);

/* ---- input files ---- */
/* Open path for reading; special files (FIFO, device, directory) are refused unless
 * allow_special. NULL after a message. */
FILE *cli_in_open(const char *opt, const char *path, int allow_special);

/* Read one line of at most cap - 1 bytes into buf (the newline and a carriage return
 * stripped). 1: a line; 0: end of file; -1: too long; -2: a NUL byte; -3: a read error. */
int cli_read_line(FILE *f, char *buf, size_t cap, size_t *len);

#endif
