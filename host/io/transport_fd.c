/* POSIX fd backend: ttys and ptys in termios raw mode, plain files, FIFOs and stdin, all read
 * through poll() with a timeout. See transport.h. */
#include "io/transport.h"
#include "io/transport_backend.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include "base/util.h"

/* The fd backend's part of a transport_t. */
typedef struct {
    int fd;
    int is_tty;  /* termios and hangup semantics apply */
    int owns_fd; /* close it (not stdin) */
} fd_state_t;

static speed_t speed_of(int baud)
{
    switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
#ifdef B460800
    case 460800: return B460800;
#endif
#ifdef B500000
    case 500000: return B500000;
#endif
#ifdef B576000
    case 576000: return B576000;
#endif
#ifdef B921600
    case 921600: return B921600;
#endif
#ifdef B1000000
    case 1000000: return B1000000;
#endif
#ifdef B1152000
    case 1152000: return B1152000;
#endif
#ifdef B1500000
    case 1500000: return B1500000;
#endif
#ifdef B2000000
    case 2000000: return B2000000;
#endif
#ifdef B3000000
    case 3000000: return B3000000;
#endif
#ifdef B4000000
    case 4000000: return B4000000;
#endif
    default: return B0;
    }
}

static long fd_read(transport_t *t, void *buf, size_t cap, int timeout_ms)
{
    fd_state_t *st = t->state;
    struct pollfd p = {st->fd, POLLIN, 0};
    int r = poll(&p, 1, timeout_ms);
    if (r < 0) {
        if (errno == EINTR) {
            return TRANSPORT_TIMEOUT; /* a signal: let the caller look at its stop flag */
        }
        util_errf(t->err, sizeof t->err, "poll %s: %s", t->path, strerror(errno));
        return TRANSPORT_ERROR;
    }
    if (r == 0) {
        return TRANSPORT_TIMEOUT;
    }
    if ((p.revents & POLLNVAL) != 0) {
        util_errf(t->err, sizeof t->err, "%s: not an open file", t->path);
        return TRANSPORT_ERROR;
    }
    ssize_t n = read(st->fd, buf, cap);
    if (n > 0) {
        return (long)n;
    }
    if (n == 0) {
        if (st->is_tty) {
            /* a tty that reads 0 bytes after poll said readable has hung up */
            util_errf(t->err, sizeof t->err, "%s hung up", t->path);
            return TRANSPORT_LOST;
        }
        return TRANSPORT_EOF;
    }
    int e = errno;
    if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR) {
        if ((p.revents & (POLLHUP | POLLERR)) != 0) {
            if (st->is_tty) {
                util_errf(t->err, sizeof t->err, "%s hung up", t->path);
                return TRANSPORT_LOST;
            }
            return TRANSPORT_EOF;
        }
        return TRANSPORT_TIMEOUT;
    }
    util_errf(t->err, sizeof t->err, "read %s: %s", t->path, strerror(e));
    if (st->is_tty && (e == EIO || e == ENXIO || e == ENODEV)) {
        /* EIO (or ENXIO, ENODEV): a USB tty read after an unplug; a pty slave whose master
         * closed reads 0 bytes instead, handled above */
        return TRANSPORT_LOST;
    }
    return TRANSPORT_ERROR;
}

static void fd_close(transport_t *t)
{
    fd_state_t *st = t->state;
    if (st->owns_fd && st->fd >= 0) {
        close(st->fd);
    }
    st->fd = -1;
}

static const transport_ops_t fd_ops = {fd_read, fd_close, "fd"};

/* Raw mode: no echo, no line editing, no CR/LF translation, no signals from bytes, 8N1, receiver
 * on, modem lines ignored; VMIN = VTIME = 0 because poll() does the waiting. */
static int make_raw(int fd, int baud, char *err, size_t err_len, const char *path)
{
    struct termios tio;
    if (tcgetattr(fd, &tio) != 0) {
        util_errf(err, err_len, "%s: cannot read terminal settings: %s", path, strerror(errno));
        return -1;
    }
    cfmakeraw(&tio);
    tio.c_cflag &= (tcflag_t)~(CSIZE | PARENB | CSTOPB | CRTSCTS);
    tio.c_cflag |= CS8 | CLOCAL | CREAD;
    tio.c_iflag &= (tcflag_t)~(IXON | IXOFF | IXANY);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    speed_t sp = speed_of(baud);
    if (sp != B0) {
        cfsetispeed(&tio, sp);
        cfsetospeed(&tio, sp);
    }
    if (tcsetattr(fd, TCSANOW, &tio) != 0) {
        util_errf(err, err_len, "%s: cannot set raw mode: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

int transport_fd_open(transport_t **out, const char *dev, int baud, char *err, size_t err_len,
                    int *transient)
{
    int dummy = 0;
    if (transient == NULL) {
        transient = &dummy;
    }
    *transient = 0;
    transport_t *t = transport_new(&fd_ops, TRANSPORT_FD, sizeof(fd_state_t));
    if (t == NULL) {
        util_errf(err, err_len, "out of memory");
        return -1;
    }
    fd_state_t *st = t->state;
    st->fd = -1;
    if (strcmp(dev, "-") == 0) {
        strcpy(t->path, "stdin");
        st->fd = STDIN_FILENO;
        st->owns_fd = 0;
        /* an interactive stdin is left as the user's terminal has it */
        st->is_tty = 0;
        *out = t;
        return 0;
    }
    if (realpath(dev, t->path) == NULL) {
        /* /dev/stdin and /proc/self/fd/N name pipes that realpath cannot resolve: open them by
         * the name given */
        int e = errno;
        if (access(dev, R_OK) != 0) {
            util_errf(err, err_len, "%s: %s", dev, strerror(e));
            *transient = (e == ENOENT || e == ENOTDIR);
            transport_free(t);
            return -1;
        }
        util_errf(t->path, sizeof t->path, "%s", dev);
    }
    st->fd = open(t->path, O_RDONLY | O_NOCTTY | O_NONBLOCK);
    if (st->fd < 0) {
        int e = errno;
        util_errf(err, err_len, "cannot open %s: %s", t->path, strerror(e));
        *transient = (e == ENOENT || e == ENXIO || e == ENODEV || e == EBUSY || e == EIO ||
                      e == EACCES || e == EAGAIN || e == EINTR);
        transport_free(t);
        return -1;
    }
    st->owns_fd = 1;
    if (isatty(st->fd)) {
        st->is_tty = 1;
        if (make_raw(st->fd, baud, err, err_len, t->path) != 0) {
            *transient = 1;
            close(st->fd);
            transport_free(t);
            return -1;
        }
    }
    *out = t;
    return 0;
}
