/* serial_port.c - host byte streams for the bench: a pty pair, a tty or a TCP port (serial_port.h). */
#define _XOPEN_SOURCE 600
#include "serial_port.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

static int raw_mode(int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) != 0)
        return -1;
    cfmakeraw(&t);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    return tcsetattr(fd, TCSANOW, &t);
}

int serial_open_pty(char *path, size_t len)
{
    int fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0 || raw_mode(fd) != 0) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
    const char *name = ptsname(fd);
    if (!name) {
        close(fd);
        return -1;
    }
    snprintf(path, len, "%s", name);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    return fd;
}

int serial_open_tty(const char *path)
{
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0)
        return -1;
    if (raw_mode(fd) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

int serial_connect_local(int port, int wait_ms)
{
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK); /* 127.0.0.1 only */
    for (int waited = 0;; waited += 50) {
        int fd = socket(AF_INET, SOCK_STREAM, 0);
        if (fd < 0)
            return -1;
        if (connect(fd, (struct sockaddr *)&a, sizeof a) == 0) {
            int one = 1;
            setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
            return fd;
        }
        close(fd);
        if (waited >= wait_ms)
            return -1;
        struct timespec ts = {0, 50000000};
        nanosleep(&ts, NULL);
    }
}

static int port_write(void *ctx, const uint8_t *p, size_t n)
{
    int fd = *(int *)ctx;
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w > 0) {
            p += w;
            n -= (size_t)w;
        } else if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
            struct pollfd pf = {fd, POLLOUT, 0};
            if (poll(&pf, 1, 100) <= 0)
                return -1;
        } else {
            return -1;
        }
    }
    return 0;
}

static int port_read(void *ctx, uint8_t *p, size_t cap)
{
    int fd = *(int *)ctx;
    struct pollfd pf = {fd, POLLIN, 0};
    (void)poll(&pf, 1, 1); /* wait up to 1 ms for data instead of spinning: the other side needs the core */
    ssize_t r = read(fd, p, cap);
    if (r > 0)
        return (int)r;
    if (r < 0 && (errno == EAGAIN || errno == EINTR || errno == EIO))
        return 0; /* EIO: the other end of a pty is not open (yet, or any more) */
    if (r == 0) { /* a raw tty returns 0 when nothing is there; a socket, when the peer closed it */
        struct stat st;
        return fstat(fd, &st) == 0 && S_ISSOCK(st.st_mode) ? -1 : 0;
    }
    return -1;
}

static uint64_t port_time(void *ctx)
{
    (void)ctx;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000ull + (uint64_t)ts.tv_nsec;
}

link_port_t serial_port(int *fd)
{
    link_port_t p = {fd, port_write, port_read, port_time};
    return p;
}
