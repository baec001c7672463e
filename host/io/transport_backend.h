/* The inside of a transport_t, shared by the seam (transport.c) and its backends
 * (transport_fd.c, transport_sp.c) and by nothing outside io/. A backend's own state (the fd
 * backend's descriptor and tty flags, the libserialport handle) is a struct private to the
 * backend's file, reached through `state`; the seam and the link only see the common part. */
#ifndef HOST_IO_TRANSPORT_BACKEND_H
#define HOST_IO_TRANSPORT_BACKEND_H

#include "io/transport.h"

/** Backend operations: read with a finite timeout, and close (which frees the backend state). */
typedef struct {
    long (*read)(transport_t *t, void *buf, size_t cap, int timeout_ms);
    void (*close)(transport_t *t);
    const char *name;
} transport_ops_t;

struct transport {
    const transport_ops_t *ops;
    transport_backend_t backend;
    char path[TRANSPORT_PATH_MAX]; /* the device actually opened (realpath of the name) */
    char err[TRANSPORT_ERR_MAX];   /* what went wrong last, for messages */
    void *state;                   /* the backend's own struct, allocated and freed by it */
};

/**
 * \brief A zeroed transport with the backend's operations and `state_size` zeroed bytes of
 *        backend state (freed by transport_free). NULL when out of memory.
 */
transport_t *transport_new(const transport_ops_t *ops, transport_backend_t backend,
                           size_t state_size);

/** \brief Frees a transport and its state without calling the backend's close (failed opens). */
void transport_free(transport_t *t);

/** \brief The fd backend's open (transport_fd.c); arguments as transport_open. */
int transport_fd_open(transport_t **out, const char *dev, int baud, char *err, size_t err_len,
                      int *transient);
/** \brief The libserialport backend's open (transport_sp.c); arguments as transport_open. */
int transport_sp_open(transport_t **out, const char *dev, int baud, char *err, size_t err_len,
                      int *transient);

#endif
