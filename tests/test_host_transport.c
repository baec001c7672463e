/* POSIX fd transport on a real pty, plain files and pipes; backend choice; the reconnecting
 * link's back-off (host/io/transport*.c). */
#include "tg8a_test.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "io/transport.h"
#include "base/util.h"

static int open_pty(int *master, char *name, size_t n)
{
    int s = -1;
    if (openpty(master, &s, NULL, NULL, NULL) != 0) {
        return -1;
    }
    snprintf(name, n, "%s", ttyname(s));
    close(s);
    return 0;
}

/* Bytes written on the master come out of the slave unchanged (raw mode: no CR/LF mapping, no
 * echo), a quiet line times out, and a closed master is a lost port. */
static void fd_backend_on_a_pty(void **state)
{
    (void)state;
    int m = -1;
    char name[256];
    assert_int_equal(open_pty(&m, name, sizeof name), 0);
    char why[512];
    assert_int_equal(transport_pick(name, why, sizeof why), TRANSPORT_FD);
    assert_non_null(strstr(why, "pseudo-terminal"));
    transport_t *t = NULL;
    char err[512];
    int transient = -1;
    assert_int_equal(transport_open(&t, name, 921600, TRANSPORT_AUTO, err, sizeof err, &transient), 0);
    assert_string_equal(transport_backend_name(t), "fd");
    char real[4096];
    assert_non_null(realpath(name, real));
    assert_string_equal(transport_path(t), real); /* the node opened, for messages */
    struct termios tio;
    int s2 = open(name, O_RDONLY | O_NOCTTY | O_NONBLOCK);
    assert_true(s2 >= 0);
    assert_int_equal(tcgetattr(s2, &tio), 0);
    assert_int_equal(tio.c_lflag & (ICANON | ECHO | ISIG), 0);
    assert_int_equal(tio.c_iflag & (ICRNL | IXON), 0);
    close(s2);

    const uint8_t msg[8] = {0xFF, '\r', '\n', 0x03, 0x11, 0x13, 0x7F, 0x00};
    assert_int_equal(write(m, msg, sizeof msg), (ssize_t)sizeof msg);
    uint8_t buf[64];
    size_t got = 0;
    for (int i = 0; i < 50 && got < sizeof msg; i++) {
        long r = transport_read(t, buf + got, sizeof buf - got, 100);
        assert_true(r >= 0);
        got += (size_t)r;
    }
    assert_int_equal(got, sizeof msg);
    assert_memory_equal(buf, msg, sizeof msg);
    /* nothing arrives: a timeout of about the requested length */
    double t0 = util_now_s();
    assert_int_equal(transport_read(t, buf, sizeof buf, 50), TRANSPORT_TIMEOUT);
    double dt = util_now_s() - t0;
    assert_true(dt >= 0.045 && dt < 2.0); /* poll()'s timeout, a loaded CI machine on the upper side */
    close(m);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_LOST);
    assert_true(strlen(transport_error(t)) > 0);
    transport_close(t);
}

static void fd_backend_file_and_pipe(void **state)
{
    (void)state;
    char path[] = "/tmp/tg8a-tr-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, "hello", 5), 5);
    close(fd);
    char why[512], err[512];
    assert_int_equal(transport_pick(path, why, sizeof why), TRANSPORT_FD);
    transport_t *t = NULL;
    assert_int_equal(transport_open(&t, path, 9600, TRANSPORT_AUTO, err, sizeof err, NULL), 0);
    uint8_t buf[16];
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), 5);
    assert_memory_equal(buf, "hello", 5);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_EOF);
    transport_close(t);
    unlink(path);

    int transient = 0;
    assert_int_equal(transport_open(&t, path, 9600, TRANSPORT_FD, err, sizeof err, &transient), -1);
    assert_non_null(strstr(err, "No such file"));
    assert_int_equal(transient, 1); /* a device that is not there yet may appear */

    assert_int_equal(transport_pick("-", why, sizeof why), TRANSPORT_FD);
    assert_int_equal(transport_open(&t, "-", 9600, TRANSPORT_AUTO, err, sizeof err, NULL), 0);
    assert_string_equal(transport_path(t), "stdin");
    transport_close(t); /* stdin is not the transport's to close */
    assert_true(fcntl(STDIN_FILENO, F_GETFD) != -1);
    assert_string_equal(transport_path(NULL), "");
    assert_int_equal(transport_pick("/dev/null", why, sizeof why), TRANSPORT_FD); /* no tty driver */
}

/* Reconnection: the device appears after some attempts; the waits double up to the cap. */
typedef struct {
    int calls;
    int waits[16];
    int appear_after;
    const char *target;
    const char *link;
    int stop_after;
} sleeper_t;

static sleeper_t sl;

static void fake_sleep(int ms, volatile sig_atomic_t *stop)
{
    if (sl.calls < 16) {
        sl.waits[sl.calls] = ms;
    }
    sl.calls++;
    if (sl.calls == sl.appear_after) {
        /* the device comes back, as a new node behind the same (udev-like) link */
        int fd = open(sl.target, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        assert_true(fd >= 0);
        assert_int_equal(write(fd, "x", 1), 1);
        close(fd);
        unlink(sl.link);
        assert_int_equal(symlink(sl.target, sl.link), 0);
    }
    if (sl.stop_after != 0 && sl.calls == sl.stop_after) {
        *stop = 1;
    }
}

static void link_reconnects_with_backoff(void **state)
{
    (void)state;
    char d[] = "/tmp/tg8a-link-XXXXXX";
    assert_non_null(mkdtemp(d));
    char target[64], lnk[64], first[64];
    snprintf(first, sizeof first, "%s/dev0", d);
    snprintf(target, sizeof target, "%s/dev1", d);
    snprintf(lnk, sizeof lnk, "%s/by-id", d);
    int fd = open(first, O_WRONLY | O_CREAT, 0644);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(symlink(first, lnk), 0);

    transport_link_t l;
    assert_int_equal(transport_link_open(&l, lnk, 115200, TRANSPORT_AUTO), 0);
    assert_int_equal(l.backend, TRANSPORT_FD);
    uint8_t buf[8];
    assert_int_equal(transport_link_read(&l, buf, sizeof buf, 10), TRANSPORT_EOF);
    /* "unplug": the node and the link go away */
    unlink(first);
    unlink(lnk);
    memset(&sl, 0, sizeof sl);
    sl.appear_after = 6;
    sl.target = target;
    sl.link = lnk;
    l.sleep_ms = fake_sleep;
    l.backoff_min_ms = 100;
    l.backoff_max_ms = 2000;
    volatile sig_atomic_t stop = 0;
    assert_int_equal(transport_link_reconnect(&l, &stop), 0);
    const int want[6] = {100, 200, 400, 800, 1600, 2000};
    assert_int_equal(sl.calls, 6);
    for (int i = 0; i < 6; i++) {
        assert_int_equal(sl.waits[i], want[i]);
    }
    assert_int_equal(l.reconnects, 1);
    assert_int_equal(l.open_failures, 5);
    assert_non_null(strstr(transport_path(l.tr), "dev1")); /* the link was resolved again */
    assert_int_equal(transport_link_read(&l, buf, sizeof buf, 10), 1);

    /* a stop request ends the waiting */
    unlink(target);
    unlink(lnk);
    memset(&sl, 0, sizeof sl);
    sl.stop_after = 3;
    sl.appear_after = -1;
    stop = 0;
    assert_int_equal(transport_link_reconnect(&l, &stop), 1);
    assert_int_equal(sl.calls, 3);
    assert_null(l.tr);
    transport_link_close(&l);
    rmdir(d);
}

static void default_sleep_is_interruptible(void **state)
{
    (void)state;
    volatile sig_atomic_t stop = 1;
    double t0 = util_now_s();
    transport_sleep_ms(5000, &stop);
    assert_true(util_now_s() - t0 < 1.0); /* returns at once when stop is set */
    stop = 0;
    t0 = util_now_s();
    transport_sleep_ms(30, &stop);
    assert_true(util_now_s() - t0 >= 0.029);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fd_backend_on_a_pty),
        cmocka_unit_test(fd_backend_file_and_pipe),
        cmocka_unit_test(link_reconnects_with_backoff),
        cmocka_unit_test(default_sleep_is_interruptible),
    };
    return cmocka_run_group_tests_name("transport_" TG8A_VARIANT, tests, NULL, NULL);
}
