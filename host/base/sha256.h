/* SHA-256 (FIPS 180-4), for the traceability of a self-test record: the hash of the limits file's
 * text says which limits a unit was tested against, whatever the file was called on the station.
 * Our own small implementation, so the tool needs no crypto library for one digest per run. */
#ifndef HOST_BASE_SHA256_H
#define HOST_BASE_SHA256_H

#include <stddef.h>
#include <stdint.h>

/** Bytes of a digest. */
#define SHA256_BYTES 32
/** Characters of its lowercase hex form, without the terminating NUL. */
#define SHA256_HEX 64

typedef struct {
    uint32_t h[8];
    uint64_t n_bytes;  /* message bytes so far (the length field of the padding) */
    uint8_t buf[64];   /* an incomplete block */
    size_t buf_len;
} sha256_t;

/** \brief Starts a digest. */
void sha256_init(sha256_t *s);

/** \brief Adds n bytes of message. */
void sha256_update(sha256_t *s, const void *data, size_t n);

/** \brief Pads, finishes and writes the 32-byte digest; s must be re-initialised to be reused. */
void sha256_final(sha256_t *s, uint8_t out[SHA256_BYTES]);

/** \brief The digest of a buffer as 64 lowercase hex digits and a NUL. */
void sha256_hex(const void *data, size_t n, char out[SHA256_HEX + 1]);

/**
 * \brief The digest of a file's bytes as hex (out: 65 chars). Returns 0, or -1 with a message
 *        naming the file.
 */
int sha256_file_hex(const char *path, char out[SHA256_HEX + 1], char *msg, size_t msglen);

#endif
