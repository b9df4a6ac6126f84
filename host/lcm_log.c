/* lcm_log.c - an LCM log file read whole, or not at all (lcm_log.h). */
#include "lcm_log.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

int lcm_log_read(const char *opt, const char *path, lcm_log_cb cb, void *user, long *events)
{
    *events = 0;
    struct stat st;
    if (stat(path, &st) != 0)
        return cli_fail("%s %s: %s", opt, path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return cli_fail("%s %s: not a regular file (an LCM log is one)", opt, path);
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log)
        return cli_fail("%s %s: cannot open the log", opt, path);
    /* every event must follow the last one exactly: its sync word, number, time, two lengths
     * (28 bytes) and its channel and data. LCM's reader skips bytes to the next sync word and
     * drops a truncated last event without a word; the positions show both. */
    int rc = 0;
    long good = 0;
    for (;;) {
        lcm_eventlog_event_t *ev = lcm_eventlog_read_next_event(log);
        if (!ev)
            break;
        const long at = ftell(log->f);
        const long size = 28L + (long)ev->channellen + (long)ev->datalen;
        if (at - good != size) {
            lcm_eventlog_free_event(ev);
            break;
        }
        good = at;
        (*events)++;
        rc = cb ? cb(user, ev) : 0;
        lcm_eventlog_free_event(ev);
        if (rc)
            break;
    }
    lcm_eventlog_destroy(log);
    if (rc)
        return rc;
    if ((long long)good != (long long)st.st_size)
        return cli_fail("%s %s: truncated or corrupt at byte %ld of %lld, after %ld events", opt, path, good,
                        (long long)st.st_size, *events);
    return 0;
}

int lcm_log_url_path(const char *url, char *buf, size_t len)
{
    if (strncmp(url, "file://", 7) != 0)
        return -1;
    const char *p = url + 7, *q = strchr(p, '?');
    const size_t n = q ? (size_t)(q - p) : strlen(p);
    if (n == 0 || n >= len)
        return -1;
    memcpy(buf, p, n);
    buf[n] = '\0';
    return 0;
}

int lcm_log_tmp_url(const char *url, char *tmp_url, size_t url_len, char *tmp_path, size_t path_len)
{
    char path[4096];
    if (lcm_log_url_path(url, path, sizeof path))
        return 1;
    const char *slash = strrchr(path, '/'), *opts = strchr(url + 7, '?');
    if (!opts || !strstr(opts, "mode=w"))
        return 1; /* LCM reads a file:// URL without mode=w: an input, not our log */
    const int dirlen = slash ? (int)(slash - path) + 1 : 0;
    if ((size_t)snprintf(tmp_path, path_len, "%.*s.%s.XXXXXX", dirlen, path, slash ? slash + 1 : path) >= path_len)
        return cli_fail("--lcm %s: the path is too long", path);
    const int fd = mkstemp(tmp_path);
    if (fd < 0)
        return cli_fail("--lcm %s: cannot create a file beside it: %s", path, strerror(errno));
    const mode_t mask = umask(0);
    umask(mask);
    (void)fchmod(fd, (mode_t)(0666 & ~mask)); /* a log's usual mode, not mkstemp's 0600 */
    close(fd);
    if ((size_t)snprintf(tmp_url, url_len, "file://%s%s", tmp_path, opts ? opts : "") >= url_len) {
        unlink(tmp_path);
        return cli_fail("--lcm %s: the URL is too long", path);
    }
    return 0;
}
