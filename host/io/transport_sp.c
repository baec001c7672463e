/* libserialport backend for real serial devices; see transport.h. Every read passes a finite
 * timeout, so a stop request or an unplug is noticed within it. */
#include "io/transport.h"
#include "io/transport_backend.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <libserialport.h>

#include "base/util.h"

/* The libserialport backend's part of a transport_t. */
typedef struct {
    struct sp_port *port;
} sp_state_t;

/* The OS's message for the last SP_ERR_FAIL, or a description of another sp_return. */
static void sp_why(enum sp_return r, char *dst, size_t n)
{
    switch (r) {
    case SP_ERR_FAIL: {
        char *m = sp_last_error_message();
        util_errf(dst, n, "%s", m != NULL ? m : "system error");
        if (m != NULL) {
            sp_free_error_message(m);
        }
        break;
    }
    case SP_ERR_ARG: util_errf(dst, n, "invalid argument"); break;
    case SP_ERR_MEM: util_errf(dst, n, "out of memory"); break;
    case SP_ERR_SUPP: util_errf(dst, n, "not supported by this device or driver"); break;
    default: util_errf(dst, n, "error %d", (int)r); break;
    }
}

/* Whether the node is a tty with a driver (what libserialport can open). */
static int has_driver(const char *path)
{
    const char *base = strrchr(path, '/');
    base = base != NULL ? base + 1 : path;
    char sys[TRANSPORT_PATH_MAX + 32];
    util_errf(sys, sizeof sys, "/sys/class/tty/%s/device", base);
    return strncmp(path, "/dev/pts/", 9) != 0 && access(sys, F_OK) == 0;
}

static long sp_read_op(transport_t *t, void *buf, size_t cap, int timeout_ms)
{
    struct sp_port *p = ((sp_state_t *)t->state)->port;
    enum sp_return r = sp_blocking_read(p, buf, cap, (unsigned int)timeout_ms);
    if (r > 0) {
        return (long)r;
    }
    char why[TRANSPORT_ERR_MAX];
    if (r == SP_OK) {
        /* Nothing within the timeout. After an unplug some drivers make read() return 0 rather
         * than fail, which sp_blocking_read reports as a timeout: ask the driver, then the node. */
        enum sp_return w = sp_input_waiting(p);
        if (w < 0) {
            sp_why(w, why, sizeof why);
            util_errf(t->err, sizeof t->err, "%s lost: %s", t->path, why);
            return TRANSPORT_LOST;
        }
        struct stat st;
        if (stat(t->path, &st) != 0) {
            util_errf(t->err, sizeof t->err, "%s disappeared", t->path);
            return TRANSPORT_LOST;
        }
        return TRANSPORT_TIMEOUT;
    }
    if (r == SP_ERR_FAIL) {
        int e = sp_last_error_code();
        if (e == EINTR || e == EAGAIN) {
            return TRANSPORT_TIMEOUT;
        }
        sp_why(r, why, sizeof why);
        util_errf(t->err, sizeof t->err, "read %s failed: %s", t->path, why);
        return TRANSPORT_LOST;
    }
    sp_why(r, why, sizeof why);
    util_errf(t->err, sizeof t->err, "libserialport read on %s: %s", t->path, why);
    return TRANSPORT_ERROR;
}

static void sp_close_op(transport_t *t)
{
    sp_state_t *st = t->state;
    if (st->port != NULL) {
        sp_close(st->port);
        sp_free_port(st->port);
        st->port = NULL;
    }
}

static const transport_ops_t sp_ops = {sp_read_op, sp_close_op, "libserialport"};

int transport_sp_open(transport_t **out, const char *dev, int baud, char *err, size_t err_len,
                    int *transient)
{
    int dummy = 0;
    if (transient == NULL) {
        transient = &dummy;
    }
    *transient = 0;
    transport_t *t = transport_new(&sp_ops, TRANSPORT_SERIALPORT, sizeof(sp_state_t));
    if (t == NULL) {
        util_errf(err, err_len, "out of memory");
        return -1;
    }
    /* udev links (/dev/serial/by-id/...) are resolved at every open: after a replug the link
     * points at the new node */
    if (realpath(dev, t->path) == NULL) {
        int e = errno;
        util_errf(err, err_len, "%s: %s", dev, strerror(e));
        *transient = (e == ENOENT || e == ENOTDIR);
        transport_free(t);
        return -1;
    }
    char why[TRANSPORT_ERR_MAX];
    struct sp_port *p = NULL;
    enum sp_return r = sp_get_port_by_name(t->path, &p);
    if (r != SP_OK || p == NULL) {
        sp_why(r, why, sizeof why);
        if (!has_driver(t->path)) {
            /* libserialport 0.1.1 only knows ttys with a driver node in sysfs */
            util_errf(err, err_len,
                      "libserialport cannot open %s (%s): not a serial device with a driver "
                      "(a pty, a file?); use --backend fd",
                      t->path, why);
        } else {
            util_errf(err, err_len, "libserialport cannot find %s: %s", t->path, why);
        }
        /* right after a replug the sysfs node may lag behind the device node: try again */
        *transient = 1;
        transport_free(t);
        return -1;
    }
    r = sp_open(p, SP_MODE_READ);
    if (r != SP_OK) {
        int e = r == SP_ERR_FAIL ? sp_last_error_code() : 0;
        sp_why(r, why, sizeof why);
        if (strncmp(t->path, "/dev/pts/", 9) == 0) {
            util_errf(err, err_len,
                     "cannot open %s with libserialport (%s): it cannot open pseudo-terminals; "
                     "use --backend fd",
                     t->path, why);
        } else if (e == EACCES) {
            util_errf(err, err_len, "cannot open %s: %s (is the user in the dialout group?)",
                     t->path, why);
            *transient = 1; /* udev may not have applied the permissions of a replugged node yet */
        } else {
            util_errf(err, err_len, "cannot open %s: %s", t->path, why);
            *transient = (r == SP_ERR_FAIL);
        }
        sp_free_port(p);
        transport_free(t);
        return -1;
    }
    const char *step = NULL;
    if ((r = sp_set_baudrate(p, baud)) != SP_OK) {
        step = "baud rate";
    } else if ((r = sp_set_bits(p, 8)) != SP_OK) {
        step = "8 data bits";
    } else if ((r = sp_set_parity(p, SP_PARITY_NONE)) != SP_OK) {
        step = "no parity";
    } else if ((r = sp_set_stopbits(p, 1)) != SP_OK) {
        step = "1 stop bit";
    } else if ((r = sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE)) != SP_OK) {
        step = "no flow control";
    }
    if (step != NULL) {
        sp_why(r, why, sizeof why);
        util_errf(err, err_len, "cannot configure %s (%s, baud %d): %s", t->path, step, baud, why);
        /* a device that vanished while being configured may come back; a refused setting not */
        *transient = (r == SP_ERR_FAIL && sp_last_error_code() != EINVAL);
        sp_close(p);
        sp_free_port(p);
        transport_free(t);
        return -1;
    }
    ((sp_state_t *)t->state)->port = p;
    *out = t;
    return 0;
}

int transport_sp_list(FILE *out, char *err, size_t err_len)
{
    struct sp_port **list = NULL;
    enum sp_return r = sp_list_ports(&list);
    if (r != SP_OK) {
        char why[TRANSPORT_ERR_MAX];
        sp_why(r, why, sizeof why);
        util_errf(err, err_len, "cannot list serial ports: %s", why);
        return -1;
    }
    int n = 0;
    for (; list != NULL && list[n] != NULL; n++) {
        struct sp_port *p = list[n];
        const char *name = sp_get_port_name(p);
        const char *desc = sp_get_port_description(p);
        fprintf(out, "%s\t%s", name != NULL ? name : "?", desc != NULL ? desc : "");
        if (sp_get_port_transport(p) == SP_TRANSPORT_USB) {
            int vid = 0, pid = 0;
            if (sp_get_port_usb_vid_pid(p, &vid, &pid) == SP_OK) {
                fprintf(out, "\tusb %04x:%04x", vid, pid);
            }
            const char *serial = sp_get_port_usb_serial(p);
            if (serial != NULL) {
                fprintf(out, " serial %s", serial);
            }
        }
        fputc('\n', out);
    }
    if (list != NULL) {
        sp_free_port_list(list);
    }
    return n;
}
