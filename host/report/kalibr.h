/* Kalibr-style IMU noise YAML (`tg8a analyze --kalibr FILE`): the gyroscope keys of Kalibr's
 * imu.yaml, from the weighted NNLS fit of the analysis (anstats.h):
 *
 *   gyroscope_noise_density  N, the angle random walk, in rad/s/sqrt(Hz) (= rad/sqrt(s)),
 *                            the continuous-time white-noise density Kalibr expects
 *   gyroscope_random_walk    K, the rate random walk, in rad/s^2/sqrt(Hz) (= rad/s/sqrt(s))
 *   update_rate              the sample rate, Hz
 *
 * with comments saying where the numbers came from. The accelerometer keys and rostopic are not
 * measured by a gyro analysis and are left for the user to add. The file is written to a
 * temporary name next to FILE and renamed, so a reader never sees a partial file.
 */
#ifndef HOST_REPORT_KALIBR_H
#define HOST_REPORT_KALIBR_H

#include <stddef.h>

#include "analyze/analysis.h"

/**
 * \brief Writes the YAML. Returns 0, or -1 with a message: N or K not observed (naming which,
 *        with its upper bound in Kalibr's unit), a rate unit that is not an angular rate, or an
 *        I/O error. No file is left behind on an error.
 */
int kalibr_write(const char *path, const an_data_t *d, const char *input, char *msg,
                 size_t msglen);

#endif
