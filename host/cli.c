/* cli.c - what every host program does at its edges: options, numbers, files (cli.h). */
#include "cli.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *program = "rrr";
static int quiet_mode;

void cli_set_quiet(int quiet) { quiet_mode = quiet; }

void cli_set_program(const char *name) { program = name; }
const char *cli_program(void) { return program; }

static volatile sig_atomic_t stop_signal;

static void on_stop_signal(int sig) { stop_signal = sig; }

void cli_stop_on_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sa.sa_flags = SA_RESETHAND; /* no SA_RESTART: a blocking wait returns EINTR; a second signal kills */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

int cli_stop_requested(void) { return (int)stop_signal; }

const char *cli_signal_name(int sig) { return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"; }

int cli_fail(const char *fmt, ...)
{
    if (quiet_mode)
        return 2;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", program);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

/* Decimal notation only: digits, one sign in front (or after the exponent), a point, an
 * exponent. strtod alone would take leading blanks, hex floats, "inf" and "nan". */
int cli_parse_double(const char *s, size_t len, double *out)
{
    char buf[64];
    if (len == 0 || len >= sizeof buf)
        return -1;
    for (size_t k = 0; k < len; k++) {
        const char ch = s[k];
        if (!((ch >= '0' && ch <= '9') || ch == '.' || ch == 'e' || ch == 'E' || ch == '+' || ch == '-'))
            return -1;
    }
    memcpy(buf, s, len);
    buf[len] = '\0';
    char *end;
    errno = 0;
    const double v = strtod(buf, &end);
    if (end != buf + len || errno == ERANGE || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static const char *shown(const char *s) { return s[0] ? s : "(empty)"; }

int cli_number(const char *opt, const char *s, double lo, double hi, const char *what, double *out)
{
    double v;
    if (cli_parse_double(s, strlen(s), &v) || !(v >= lo && v <= hi))
        return cli_fail("%s '%s': expected %s, a number from %g to %g", opt, shown(s), what, lo, hi);
    *out = v;
    return 0;
}

int cli_whole(const char *opt, const char *s, unsigned long long lo, unsigned long long hi, unsigned long long *out)
{
    const size_t n = strlen(s);
    int ok = n > 0 && n <= 20;
    for (size_t k = 0; ok && k < n; k++)
        ok = s[k] >= '0' && s[k] <= '9';
    unsigned long long v = 0;
    if (ok) {
        char *end;
        errno = 0;
        v = strtoull(s, &end, 10);
        ok = errno == 0 && *end == '\0';
    }
    if (!ok || v < lo || v > hi)
        return cli_fail("%s '%s': expected a whole number from %llu to %llu", opt, shown(s), lo, hi);
    *out = v;
    return 0;
}

int cli_list(const char *opt, const char *s, int n, int allow_one, double lo, double hi, const char *what, double *out)
{
    int k = 0;
    const char *p = s;
    for (;;) {
        const char *comma = strchr(p, ',');
        const size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if (k >= n || cli_parse_double(p, len, &out[k]) || !(out[k] >= lo && out[k] <= hi))
            break;
        k++;
        if (!comma) {
            if (k == 1 && allow_one && n > 1) {
                for (int i = 1; i < n; i++)
                    out[i] = out[0];
                return 0;
            }
            if (k == n)
                return 0;
            break;
        }
        p = comma + 1;
    }
    if (allow_one && n > 1)
        return cli_fail("%s '%s': expected %s: one number or %d, comma-separated, each from %g to %g", opt, shown(s),
                        what, n, lo, hi);
    return cli_fail("%s '%s': expected %s: %d numbers, comma-separated, each from %g to %g", opt, shown(s), what, n, lo,
                    hi);
}

static int named(const char *const *list, const char *s)
{
    for (; list && *list; list++)
        if (strcmp(*list, s) == 0)
            return 1;
    return 0;
}

int cli_take_own(int argc, char **argv, const char *prog, const char *const *own, const char *const *flags,
                 int (*take)(void *user, const char *name, const char *value), void *user, char **rest, int *nrest)
{
    *nrest = 0;
    rest[(*nrest)++] = (char *)prog;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        int rc = 0;
        if (named(flags, o))
            rc = take(user, o, NULL);
        else if (!named(own, o))
            rest[(*nrest)++] = argv[i];
        else if (i + 1 >= argc)
            rc = cli_fail("option %s needs a value", o);
        else
            rc = take(user, o, argv[++i]);
        if (rc)
            return rc;
    }
    rest[*nrest] = NULL;
    return 0;
}

/* ---- output files ---- */
int cli_out_check(const char *opt, const char *path)
{
    struct stat st;
    if (path[0] == '\0')
        return cli_fail("%s: an empty path", opt);
    if (strlen(path) >= 4000)
        return cli_fail("%s: the path is longer than 4000 characters", opt);
    if (lstat(path, &st) == 0) {
        if (S_ISLNK(st.st_mode))
            return cli_fail("%s %s: is a symbolic link (refused: name the file itself)", opt, path);
        if (S_ISDIR(st.st_mode))
            return cli_fail("%s %s: is a directory (expected a file name)", opt, path);
        if (!S_ISREG(st.st_mode))
            return cli_fail("%s %s: is not a regular file (a FIFO, a device or a socket: refused)", opt, path);
    } else if (errno != ENOENT && errno != ENOTDIR) { /* ENOTDIR: the folder check below says it */
        return cli_fail("%s %s: %s", opt, path, strerror(errno));
    }
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash == dir)
        dir[1] = '\0';
    else if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    if (slash && slash[1] == '\0' && slash != dir)
        return cli_fail("%s %s: expected a file name, not a folder", opt, path);
    if (stat(dir, &st) != 0)
        return errno == ENOTDIR ? cli_fail("%s %s: %s is not a folder", opt, path, dir)
                                : cli_fail("%s %s: the folder %s: %s", opt, path, dir, strerror(errno));
    if (!S_ISDIR(st.st_mode))
        return cli_fail("%s %s: %s is not a folder", opt, path, dir);
    return 0;
}

int cli_out_open(cli_out_t *o, const char *opt, const char *path)
{
    o->f = NULL;
    int rc = cli_out_check(opt, path);
    if (rc)
        return rc;
    snprintf(o->path, sizeof o->path, "%s", path);
    const char *slash = strrchr(path, '/');
    const int dirlen = slash ? (int)(slash - path) + 1 : 0;
    snprintf(o->tmp, sizeof o->tmp, "%.*s.%s.XXXXXX", dirlen, path, slash ? slash + 1 : path);
    const int fd = mkstemp(o->tmp);
    if (fd < 0)
        return cli_fail("%s %s: cannot create a file beside it: %s", opt, path, strerror(errno));
    const mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd, (mode_t)(0666 & ~mask));
    o->f = fdopen(fd, "w");
    if (!o->f) {
        close(fd);
        unlink(o->tmp);
        return cli_fail("%s %s: %s", opt, path, strerror(errno));
    }
    return 0;
}

int cli_out_commit(cli_out_t *o, const char *opt)
{
    if (!o->f)
        return 0;
    const long written = ftell(o->f);
    int err = 0;
    if (fflush(o->f) != 0 || ferror(o->f))
        err = errno ? errno : EIO;
    if (!err && fsync(fileno(o->f)) != 0)
        err = errno;
    if (fclose(o->f) != 0 && !err)
        err = errno;
    o->f = NULL;
    if (!err && rename(o->tmp, o->path) != 0)
        err = errno;
    if (err) {
        unlink(o->tmp);
        return cli_fail("%s %s: write failed after %ld bytes: %s (nothing written)", opt, o->path, written,
                        strerror(err));
    }
    return 0;
}

void cli_out_abort(cli_out_t *o)
{
    if (o->f) {
        fclose(o->f);
        o->f = NULL;
        unlink(o->tmp);
    }
}

/* ---- input files ---- */
FILE *cli_in_open(const char *opt, const char *path, int allow_special)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        cli_fail("%s %s: %s", opt, path, strerror(errno));
        return NULL;
    }
    if (S_ISDIR(st.st_mode)) {
        cli_fail("%s %s: is a directory (expected a file)", opt, path);
        return NULL;
    }
    if (!S_ISREG(st.st_mode) && !allow_special) {
        cli_fail("%s %s: is not a regular file (a FIFO, a device or a socket: refused)", opt, path);
        return NULL;
    }
    FILE *f = fopen(path, "r");
    if (!f)
        cli_fail("%s %s: %s", opt, path, strerror(errno));
    return f;
}

int cli_read_line(FILE *f, char *buf, size_t cap, size_t *len)
{
    size_t n = 0;
    int ch;
    while ((ch = getc(f)) != EOF) {
        if (ch == '\n')
            break;
        if (ch == '\0')
            return -2;
        if (n + 1 >= cap)
            return -1;
        buf[n++] = (char)ch;
    }
    if (ch == EOF) {
        if (ferror(f))
            return -3;
        if (n == 0)
            return 0;
    }
    if (n > 0 && buf[n - 1] == '\r')
        n--;
    buf[n] = '\0';
    *len = n;
    return 1;
}
