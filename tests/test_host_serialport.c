/* The libserialport backend (host/io/transport_sp.c) against CMocka mocks of libserialport, linked
 * in with -Wl,--wrap (tests/test_host_serialport.ldflags): configuration, open failures, finite
 * timeouts, read errors and unplugs, the reconnection that follows, and the port list. */
#include "tg8a_test.h"

#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <libserialport.h>

#include "io/transport.h"

/* A fake port: the backend only passes the pointer around. */
static char fake_port_storage[16];
#define FAKE_PORT ((struct sp_port *)(void *)fake_port_storage)

static int n_free, n_close, n_open;
static int last_errno;

enum sp_return __wrap_sp_get_port_by_name(const char *portname, struct sp_port **port_ptr);
enum sp_return __wrap_sp_get_port_by_name(const char *portname, struct sp_port **port_ptr)
{
    check_expected(portname);
    enum sp_return r = (enum sp_return)mock();
    *port_ptr = r == SP_OK ? FAKE_PORT : NULL;
    return r;
}

enum sp_return __wrap_sp_open(struct sp_port *port, enum sp_mode flags);
enum sp_return __wrap_sp_open(struct sp_port *port, enum sp_mode flags)
{
    assert_ptr_equal(port, FAKE_PORT);
    assert_int_equal(flags, SP_MODE_READ);
    n_open++;
    last_errno = (int)mock();
    return (enum sp_return)mock();
}

#define SETTER(name, type)                                                                       \
    enum sp_return __wrap_sp_set_##name(struct sp_port *port, type v);                          \
    enum sp_return __wrap_sp_set_##name(struct sp_port *port, type v)                           \
    {                                                                                            \
        assert_ptr_equal(port, FAKE_PORT);                                                       \
        check_expected(v);                                                                       \
        return (enum sp_return)mock();                                                           \
    }
SETTER(baudrate, int)
SETTER(bits, int)
SETTER(parity, enum sp_parity)
SETTER(stopbits, int)
SETTER(flowcontrol, enum sp_flowcontrol)

enum sp_return __wrap_sp_blocking_read(struct sp_port *port, void *buf, size_t count,
                                       unsigned int timeout_ms);
enum sp_return __wrap_sp_blocking_read(struct sp_port *port, void *buf, size_t count,
                                       unsigned int timeout_ms)
{
    assert_ptr_equal(port, FAKE_PORT);
    /* the contract of this backend: never an infinite (0) timeout */
    assert_true(timeout_ms > 0);
    check_expected(timeout_ms);
    int r = (int)mock();
    last_errno = (int)mock();
    if (r > 0) {
        assert_true((size_t)r <= count);
        memset(buf, 0xA5, (size_t)r);
    }
    return (enum sp_return)r;
}

enum sp_return __wrap_sp_input_waiting(struct sp_port *port);
enum sp_return __wrap_sp_input_waiting(struct sp_port *port)
{
    assert_ptr_equal(port, FAKE_PORT);
    int r = (int)mock();
    last_errno = (int)mock();
    return (enum sp_return)r;
}

enum sp_return __wrap_sp_close(struct sp_port *port);
enum sp_return __wrap_sp_close(struct sp_port *port)
{
    assert_ptr_equal(port, FAKE_PORT);
    n_close++;
    return SP_OK;
}

void __wrap_sp_free_port(struct sp_port *port);
void __wrap_sp_free_port(struct sp_port *port)
{
    assert_ptr_equal(port, FAKE_PORT);
    n_free++;
}

int __wrap_sp_last_error_code(void);
int __wrap_sp_last_error_code(void)
{
    return last_errno;
}

char *__wrap_sp_last_error_message(void);
char *__wrap_sp_last_error_message(void)
{
    char *m = malloc(128);
    snprintf(m, 128, "%s", strerror(last_errno));
    return m;
}

void __wrap_sp_free_error_message(char *message);
void __wrap_sp_free_error_message(char *message)
{
    free(message);
}

/* port list */
static const char *list_names[3];
static int list_n;
static enum sp_return list_result;
static struct sp_port *list_ports_storage[4];

enum sp_return __wrap_sp_list_ports(struct sp_port ***list_ptr);
enum sp_return __wrap_sp_list_ports(struct sp_port ***list_ptr)
{
    if (list_result != SP_OK) {
        last_errno = EACCES;
        *list_ptr = NULL;
        return list_result;
    }
    for (int i = 0; i < list_n; i++) {
        list_ports_storage[i] = (struct sp_port *)(void *)&list_names[i];
    }
    list_ports_storage[list_n] = NULL;
    *list_ptr = list_ports_storage;
    return SP_OK;
}

void __wrap_sp_free_port_list(struct sp_port **ports);
void __wrap_sp_free_port_list(struct sp_port **ports)
{
    assert_ptr_equal(ports, list_ports_storage);
    n_free++;
}

char *__wrap_sp_get_port_name(const struct sp_port *port);
char *__wrap_sp_get_port_name(const struct sp_port *port)
{
    return (char *)*(const char *const *)(const void *)port;
}

char *__wrap_sp_get_port_description(const struct sp_port *port);
char *__wrap_sp_get_port_description(const struct sp_port *port)
{
    (void)port;
    return (char *)"USB serial";
}

enum sp_transport __wrap_sp_get_port_transport(const struct sp_port *port);
enum sp_transport __wrap_sp_get_port_transport(const struct sp_port *port)
{
    return (const void *)port == (const void *)&list_names[0] ? SP_TRANSPORT_USB
                                                               : SP_TRANSPORT_NATIVE;
}

enum sp_return __wrap_sp_get_port_usb_vid_pid(const struct sp_port *port, int *vid, int *pid);
enum sp_return __wrap_sp_get_port_usb_vid_pid(const struct sp_port *port, int *vid, int *pid)
{
    (void)port;
    *vid = 0x0403;
    *pid = 0x6015;
    return SP_OK;
}

char *__wrap_sp_get_port_usb_serial(const struct sp_port *port);
char *__wrap_sp_get_port_usb_serial(const struct sp_port *port)
{
    (void)port;
    return (char *)"TG8A0042";
}

/* ---------------------------------------------------------------------------------------------
 * Helpers
 */

static char devpath[64];

static int setup(void **state)
{
    (void)state;
    /* a real file stands in for the device node: the backend resolves and stats the path */
    snprintf(devpath, sizeof devpath, "/tmp/tg8a-sp-XXXXXX");
    int fd = mkstemp(devpath);
    if (fd < 0) {
        return -1;
    }
    close(fd);
    n_free = n_close = n_open = 0;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    unlink(devpath);
    return 0;
}

static void expect_good_open(int baud)
{
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, 0);
    will_return(__wrap_sp_open, SP_OK);
    expect_value(__wrap_sp_set_baudrate, v, baud);
    will_return(__wrap_sp_set_baudrate, SP_OK);
    expect_value(__wrap_sp_set_bits, v, 8);
    will_return(__wrap_sp_set_bits, SP_OK);
    expect_value(__wrap_sp_set_parity, v, SP_PARITY_NONE);
    will_return(__wrap_sp_set_parity, SP_OK);
    expect_value(__wrap_sp_set_stopbits, v, 1);
    will_return(__wrap_sp_set_stopbits, SP_OK);
    expect_value(__wrap_sp_set_flowcontrol, v, SP_FLOWCONTROL_NONE);
    will_return(__wrap_sp_set_flowcontrol, SP_OK);
}

static transport_t *open_ok(void)
{
    expect_good_open(921600);
    transport_t *t = NULL;
    char err[512];
    int transient = -1;
    assert_int_equal(transport_open(&t, devpath, 921600, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     0);
    assert_string_equal(transport_backend_name(t), "libserialport");
    return t;
}

static void expect_read(unsigned timeout, int result, int err)
{
    expect_value(__wrap_sp_blocking_read, timeout_ms, timeout);
    will_return(__wrap_sp_blocking_read, result);
    will_return(__wrap_sp_blocking_read, err);
}

/* ---------------------------------------------------------------------------------------------
 * Tests
 */

static void open_configures_8n1(void **state)
{
    (void)state;
    transport_t *t = open_ok();
    assert_int_equal(n_open, 1);
    transport_close(t);
    assert_int_equal(n_close, 1);
    assert_int_equal(n_free, 1);
}

static void open_failures(void **state)
{
    (void)state;
    char err[512];
    int transient = -1;
    transport_t *t = NULL;
    /* permission denied: a clear hint, and worth retrying after a replug (udev) */
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, EACCES);
    will_return(__wrap_sp_open, SP_ERR_FAIL);
    assert_int_equal(transport_open(&t, devpath, 115200, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     -1);
    assert_null(t);
    assert_non_null(strstr(err, "dialout"));
    assert_non_null(strstr(err, strerror(EACCES)));
    assert_int_equal(transient, 1);
    assert_int_equal(n_free, 1); /* nothing leaks */

    /* busy */
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, EBUSY);
    will_return(__wrap_sp_open, SP_ERR_FAIL);
    assert_int_equal(transport_open(&t, devpath, 115200, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     -1);
    assert_non_null(strstr(err, strerror(EBUSY)));
    assert_int_equal(transient, 1);

    /* unknown to libserialport */
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_ERR_ARG);
    assert_int_equal(transport_open(&t, devpath, 115200, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     -1);
    /* the stand-in node has no tty driver in sysfs: the message says what to use instead */
    assert_non_null(strstr(err, "not a serial device"));
    assert_non_null(strstr(err, "--backend fd"));
    assert_int_equal(transient, 1);

    /* a baud rate the driver refuses: closed again, and not worth retrying */
    n_free = n_close = 0;
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, 0);
    will_return(__wrap_sp_open, SP_OK);
    expect_value(__wrap_sp_set_baudrate, v, 123);
    will_return(__wrap_sp_set_baudrate, SP_ERR_ARG);
    assert_int_equal(transport_open(&t, devpath, 123, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     -1);
    assert_non_null(strstr(err, "baud rate"));
    assert_non_null(strstr(err, "123"));
    assert_int_equal(transient, 0);
    assert_int_equal(n_close, 1);
    assert_int_equal(n_free, 1);

    /* the device node does not exist (realpath fails before libserialport is asked) */
    assert_int_equal(transport_open(&t, "/dev/tg8a-no-such-tty", 115200, TRANSPORT_SERIALPORT, err,
                                  sizeof err, &transient),
                     -1);
    assert_non_null(strstr(err, "No such file"));
    assert_int_equal(transient, 1);
}

/* libserialport cannot open ptys: the message says what to do instead. */
static void pty_given_to_libserialport(void **state)
{
    (void)state;
    int m = -1, s = -1;
    assert_int_equal(openpty(&m, &s, NULL, NULL, NULL), 0);
    char name[64];
    snprintf(name, sizeof name, "%s", ttyname(s));
    expect_string(__wrap_sp_get_port_by_name, portname, name);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, ENOTTY);
    will_return(__wrap_sp_open, SP_ERR_FAIL);
    char err[512];
    int transient = -1;
    transport_t *t = NULL;
    assert_int_equal(transport_open(&t, name, 115200, TRANSPORT_SERIALPORT, err, sizeof err,
                                  &transient),
                     -1);
    assert_non_null(strstr(err, "pseudo-terminals"));
    assert_non_null(strstr(err, "--backend fd"));
    assert_int_equal(transient, 0);
    close(s);
    close(m);
}

static void reads_timeouts_and_unplug(void **state)
{
    (void)state;
    transport_t *t = open_ok();
    uint8_t buf[256];
    /* data */
    expect_read(100, 17, 0);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), 17);
    assert_int_equal(buf[16], 0xA5);
    /* a timeout: the driver still answers and the node exists */
    expect_read(250, 0, 0);
    will_return(__wrap_sp_input_waiting, 0);
    will_return(__wrap_sp_input_waiting, 0);
    assert_int_equal(transport_read(t, buf, sizeof buf, 250), TRANSPORT_TIMEOUT);
    /* a caller asking for no timeout still gets a finite one */
    expect_read(1, 0, 0);
    will_return(__wrap_sp_input_waiting, 0);
    will_return(__wrap_sp_input_waiting, 0);
    assert_int_equal(transport_read(t, buf, sizeof buf, 0), TRANSPORT_TIMEOUT);
    /* interrupted */
    expect_read(100, SP_ERR_FAIL, EINTR);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_TIMEOUT);
    /* unplug as a read error */
    expect_read(100, SP_ERR_FAIL, EIO);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_LOST);
    assert_non_null(strstr(transport_error(t), strerror(EIO)));
    /* unplug that looks like a timeout: the driver fails the input query */
    expect_read(100, 0, 0);
    will_return(__wrap_sp_input_waiting, SP_ERR_FAIL);
    will_return(__wrap_sp_input_waiting, ENODEV);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_LOST);
    assert_non_null(strstr(transport_error(t), "lost"));
    /* an invalid-argument result is not an unplug */
    expect_read(100, SP_ERR_ARG, 0);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_ERROR);
    /* unplug that looks like a timeout and leaves the driver quiet: the node is gone */
    unlink(devpath);
    expect_read(100, 0, 0);
    will_return(__wrap_sp_input_waiting, 0);
    will_return(__wrap_sp_input_waiting, 0);
    assert_int_equal(transport_read(t, buf, sizeof buf, 100), TRANSPORT_LOST);
    assert_non_null(strstr(transport_error(t), "disappeared"));
    transport_close(t);
    assert_int_equal(n_close, 1);
    int fd = open(devpath, O_WRONLY | O_CREAT, 0600); /* for teardown */
    close(fd);
}

/* Unplug while logging: the link reports the loss, then reopens with doubling waits until the
 * device answers again; the port is opened fresh and configured again. */
static int waits[16], n_waits;
static void record_sleep(int ms, volatile sig_atomic_t *stop)
{
    (void)stop;
    if (n_waits < 16) {
        waits[n_waits] = ms;
    }
    n_waits++;
}

static void unplug_then_reconnect(void **state)
{
    (void)state;
    transport_link_t l;
    expect_good_open(460800);
    assert_int_equal(transport_link_open(&l, devpath, 460800, TRANSPORT_SERIALPORT), 0);
    l.sleep_ms = record_sleep;
    l.backoff_min_ms = 100;
    l.backoff_max_ms = 400;
    n_waits = 0;
    uint8_t buf[64];
    expect_read(100, SP_ERR_FAIL, EIO);
    assert_int_equal(transport_link_read(&l, buf, sizeof buf, 100), TRANSPORT_LOST);
    assert_non_null(strstr(l.err, strerror(EIO)));
    /* four failed attempts (not there, not there, busy, not there), then success */
    for (int i = 0; i < 2; i++) {
        expect_string(__wrap_sp_get_port_by_name, portname, devpath);
        will_return(__wrap_sp_get_port_by_name, SP_ERR_FAIL);
    }
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, EBUSY);
    will_return(__wrap_sp_open, SP_ERR_FAIL);
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_ERR_FAIL);
    expect_good_open(460800);
    volatile sig_atomic_t stop = 0;
    assert_int_equal(transport_link_reconnect(&l, &stop), 0);
    const int want[5] = {100, 200, 400, 400, 400};
    assert_int_equal(n_waits, 5);
    for (int i = 0; i < 5; i++) {
        assert_int_equal(waits[i], want[i]);
    }
    assert_int_equal(l.reconnects, 1);
    assert_int_equal(l.open_failures, 4);
    expect_read(100, 9, 0);
    assert_int_equal(transport_link_read(&l, buf, sizeof buf, 100), 9);

    /* a permanent failure while reopening (the driver now refuses the baud rate) ends it */
    n_waits = 0;
    expect_string(__wrap_sp_get_port_by_name, portname, devpath);
    will_return(__wrap_sp_get_port_by_name, SP_OK);
    will_return(__wrap_sp_open, 0);
    will_return(__wrap_sp_open, SP_OK);
    expect_value(__wrap_sp_set_baudrate, v, 460800);
    will_return(__wrap_sp_set_baudrate, SP_ERR_SUPP);
    assert_int_equal(transport_link_reconnect(&l, &stop), -1);
    assert_int_equal(n_waits, 1);
    assert_non_null(strstr(l.err, "baud"));
    transport_link_close(&l);
}

static void list_ports(void **state)
{
    (void)state;
    char err[256];
    char *out = NULL;
    size_t len = 0;
    list_names[0] = "/dev/ttyUSB0";
    list_names[1] = "/dev/ttyS0";
    list_n = 2;
    list_result = SP_OK;
    FILE *f = open_memstream(&out, &len);
    assert_int_equal(transport_sp_list(f, err, sizeof err), 2);
    fclose(f);
    assert_string_equal(out, "/dev/ttyUSB0\tUSB serial\tusb 0403:6015 serial TG8A0042\n"
                             "/dev/ttyS0\tUSB serial\n");
    free(out);
    list_n = 0;
    f = open_memstream(&out, &len);
    assert_int_equal(transport_sp_list(f, err, sizeof err), 0);
    fclose(f);
    assert_string_equal(out, "");
    free(out);
    list_result = SP_ERR_FAIL;
    f = open_memstream(&out, &len);
    assert_int_equal(transport_sp_list(f, err, sizeof err), -1);
    fclose(f);
    free(out);
    assert_non_null(strstr(err, strerror(EACCES)));
    list_result = SP_OK;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(open_configures_8n1, setup, teardown),
        cmocka_unit_test_setup_teardown(open_failures, setup, teardown),
        cmocka_unit_test_setup_teardown(pty_given_to_libserialport, setup, teardown),
        cmocka_unit_test_setup_teardown(reads_timeouts_and_unplug, setup, teardown),
        cmocka_unit_test_setup_teardown(unplug_then_reconnect, setup, teardown),
        cmocka_unit_test_setup_teardown(list_ports, setup, teardown),
    };
    return cmocka_run_group_tests_name("serialport_" TG8A_VARIANT, tests, NULL, NULL);
}
