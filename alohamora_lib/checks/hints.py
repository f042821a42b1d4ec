"""The catalogue of hints: the words a failed check says for each usual mistake, and what each exercise returns.

Data only: the checks (:mod:`.lesson01` ... :mod:`.lesson05`) name a hint by its key; a hint names the mistake in
plain words without handing over the solution.
"""

#: The hint of each usual mistake, by its key.
HINTS = {
    "handout": "this is the handout's formula (raw + b) / s, about 100 000 g at rest: it holds for a bias in counts "
               "and a scale in counts per g, but IMUParams stores s in g per count and b in g: let the units decide "
               "how raw, s and b combine (and give the result in m/s²)",
    "in_g": "the result is in g, not m/s²: one g is 9.81 m/s²",
    "degrees": "the numbers are 57.3 (180/pi) times too large: degrees per second where the library works in "
               "radians per second; the gyro's sensitivity is given in degrees per second: convert to radians once, "
               "and leave the result in radians (no np.degrees, no 180/pi)",
    "radians_twice": "the numbers are 57.3 (180/pi) times too small: converted to radians twice, or divided by "
                     "180/pi where pi/180 was meant: convert degrees to radians once",
    "gyro_rows": "the gyro rows are not reordered: vals stores the gyro as wz, wx, wy (rows 3, 4, 5), and the "
                 "result's columns are wx, wy, wz",
    "bias_motion": "the bias is not the mean of the first n_rest samples: it must be taken at rest, at the start (a "
                   "bias taken during motion, or over the whole set, absorbs part of the motion)",
    "no_bias": "no bias was subtracted: at rest the gyro reads a few hundred counts, not 0; subtract its rest "
               "level, measured on the first n_rest samples, before scaling",
    "precision": "float16 keeps about 3 significant digits and float32 about 7 (which the check accepts unless its "
                 "errors add up): compute in float64, NumPy's default",
    "uint16": "some rates are about 1106 rad/s, 65536 counts: the counts are uint16, unsigned 16-bit integers, "
              "which cannot go below 0, so a subtraction below 0 wrapped around to 65536 minus a little: turn the "
              "counts into floats before subtracting",
    "euler_sum": "this adds the body rates to the Euler angles (roll += wx dt, pitch += wy dt, yaw += wz dt), the "
                 "naive method of this lesson: body rates are not Euler-angle rates once the body is tilted; turn "
                 "the attitude itself, as a rotation about the body's axes",
    "rotvec_degrees": "the turn is 57.3 (180/pi) times too small: Rotation.from_rotvec(..., degrees=True) reads its "
                      "vector in degrees, but rate times dt is in radians (rad/s times s): no degrees=True",
    "turn_degrees": "the turn is 57.3 (180/pi) times too large: the rates come in rad/s already, so rate times dt "
                    "is in radians: no np.degrees, no 180/pi",
    "gyro_step_rotation": "gyro_step returned a scipy Rotation: it must return the attitude as a (4,) quaternion "
                          "[x, y, z, w] (the Rotation's as_quat()), which integrate feeds into the next step",
    "slerp_frame": "the step from R_i to R_(i+1) is taken in the world frame but applied in the body frame, on the "
                   "right: the relative rotation must be measured in the frame in which it is applied",
    "slerp_end": "at t = ts[-1] (the last frame's time) there is no frame after it, so the index runs past the end: "
                 "use the last step, from frame M-2 to frame M-1, there (its fraction s is 1)",
    "vicon_length": "the mask has one entry per Vicon frame, shape (M,): it must have one per IMU sample, shape "
                    "(N,), True for the IMU samples inside Vicon's time range",
    "float32_time": "the timestamps lost their digits: unix times of about 1.3e9 s in float32 are 128 s apart; keep "
                    "timestamps in float64",
    "up_x_sign": "x has the wrong sign: at a positive pitch (nose down) world up leans towards the tail, the body's "
                 "-x",
    "not_rotation": "return a scipy Rotation, of one rotation per requested time",
    "not_bool": "return booleans (True / False), one per IMU sample",
    "not_array": "the lesson's next cells compute with the result as an array (a list has no .T and cannot be "
                 "divided by a number)",
    "accel": "let the units decide the formula: s is in g per count, b in g, and the result in m/s²; the "
             "accelerometer is rows 0, 1, 2 of vals",
    "gyro": "the result is [wx, wy, wz] in rad/s, each with its rest level (the mean of its first n_rest samples) "
            "subtracted: check the factor per count, its unit and the row order",
    "overlap": "True exactly for the IMU samples from the first to the last Vicon timestamp, both ends included",
    "slerp": "each time t lies in one step, from frame i to frame i+1 (the last step for t = ts[-1]); the result "
             "turns from R[i] towards R[i+1] about one fixed axis, by the fraction of the step elapsed",
    "gyro_step": "turn the attitude q by the mean rate over the step, about the body's axes, for dt seconds",
    "quat_shape": "return a (4,) quaternion [x, y, z, w] (a Rotation's as_quat())",
    "quat_norm": "a rotation's quaternion has length 1: compose rotations, do not add quaternions",
    "integrate": "entry 0 is start, at t[0]; each next entry is your gyro_step from the previous entry over its own "
                 "step of time: N rotations in all",
    "roll_pitch": "roll and pitch in rad, one row [roll, pitch] per sample: work a few attitudes out by hand "
                  "(level, rolled, pitched, upside down), minding the course's sign of pitch (positive is nose down)",
    "gravity_in_body": "world up, (0, 0, 1) in the world, seen from the body: check your result at level, rolled "
                       "90° and pitched 90° (nose down: up along the body's -x)",
    "complementary_step": "h_next blends the previous h, as seen from the new body frame, with the accelerometer's "
                          "direction, weighted alpha and 1 - alpha",
    "loop": "the one-step cases pass but the loop does not: carry h from step to step unchanged",
    "left_right": "the increment is multiplied on the wrong side: on the left it turns the body about the world's "
                  "axes, but the gyro measures turns about the body's own axes, which act on the other side",
    "atan": "roll is folded into ±90°: atan of the ratio a_y / a_z loses the signs of a_y and a_z; the two-argument "
            "arctangent keeps both",
    "alpha_swap": "alpha is the wrong way round: alpha is the weight of the gyro path, h = alpha * (gyro "
                  "prediction) + (1 - alpha) * (accelerometer) (the seed report's alpha is our 1 - alpha)",
    "alpha_swap_tau": "alpha is the wrong way round: alpha is the gyro path's weight, nearer 1 the longer tau is: "
                      "alpha = exp(-dt / tau), tau = -dt / ln(alpha); 1 - alpha is the accelerometer's weight",
    "transposed": "the array is transposed: return one row per sample",
    "scalar_first": "the quaternion is scalar-first: the library (and scipy) use scalar-last [x, y, z, w]",
    "trapezoid": "one sample's rate was used for the whole step: the rate over a step is the mean of its two "
                 "samples' rates (the trapezoid rule)",
    "strict": "the first and last Vicon instants count as inside: an IMU sample exactly at either end is True",
    "not_mask": "return a boolean mask of shape (N,), one entry per IMU sample, not the indices",
    "euler_lerp": "the interpolation takes the long way round ±180° (Euler angles or matrix entries interpolated): "
                  "interpolate the rotation from one frame to the next, about one fixed axis (lesson 02's SLERP)",
    "not_normalised": "the accelerometer reading was blended as it is, in m/s²: only its direction, of length 1, is "
                      "blended",
    "by_g": "the accelerometer reading was divided by g: under motion |a| is not 9.81, and only its direction (of "
            "length 1, whatever |a| is) is blended",
    "normalised_h": "leave h_next as the blend gives it, do not divide it by its length: the exercise asks for the "
                    "plain blend (a little shorter than 1; the filter normalises only when it builds the attitude)",
    "input_w_first": "q comes in scalar-last, [x, y, z, w], as scipy reads and writes quaternions: do not reorder it",
    "fixed_dt": "the steps are not all equally long: each step lasts the time between its two samples, not t[1] - "
                "t[0] or 0.01 s",
    "one_late": "each attitude is one sample late: the result starts with start at t[0], and entry k is the "
                "attitude after the step from t[k-1] to t[k]",
    "atan2_order": "np.arctan2(y, x) takes the opposite side first (y, then x): its two arguments are the other way "
                   "round",
    "pitch_sign": "pitch has the wrong sign: in this course positive pitch is nose down (a right-handed turn about "
                  "the body's y, which points to the left), and a nose-down body sees world up lean towards its "
                  "tail, a negative a_x",
    "step_forward": "the up direction is turned the wrong way: h is fixed in the world and seen from the previous "
                    "body frame; the body turned by step, so seen from the new frame h turns the opposite way, by "
                    "the inverse of step",
    "tau_dt": "tau and alpha are linked through the sample period dt: alpha = exp(-dt / tau), tau = -dt / ln(alpha)",
    "tau_sign": "the sign is off: alpha = exp(-dt / tau) is below 1 for every tau > 0, and tau = -dt / ln(alpha) is "
                "positive, because ln(alpha) < 0 for alpha in (0, 1)",
    "tau_log10": "np.log10 is the base-10 logarithm: exp and ln belong together, so use np.log (the natural "
                 "logarithm)",
    "tau_approx": "that is only a first-order approximation of tau (alpha * dt / (1 - alpha) undoes alpha ≈ tau / "
                  "(tau + dt), dt / (1 - alpha) undoes alpha ≈ 1 - dt / tau), a few % off at alpha = 0.96: the "
                  "exercise asks for the exact inverse of alpha = exp(-dt / tau), tau = -dt / ln(alpha)",
    "tilt_degrees": "the angles are 57.3 (180/pi) times too large: roll_pitch returns roll and pitch in radians, as "
                    "np.arctan2 gives them: no np.degrees, no 180/pi",
    "unit_vector_g": "every value is 9.81 times the expected one: gravity_in_body returns the direction of world up "
                     "in the body frame, a unit vector (length 1, no unit), not the accelerometer's reading in "
                     "m/s²: leave out the 9.81",
    "inputs_radians_twice": "roll and pitch come in radians already: use them as they are, without np.radians or "
                            "pi/180",
    "roll_sin_cos": "sin and cos of roll are swapped between y and z: at level (roll = pitch = 0) up is the body's "
                    "z, (0, 0, 1), and rolled by +90° (left side up) it is the body's y, (0, 1, 0)",
    "no_accel_term": "the accelerometer's part is missing: the new h blends the gyro's prediction (weight alpha) "
                     "with the accelerometer's direction (weight 1 - alpha)",
    "tau_inverted": "tau_from_alpha must undo alpha_from_tau: alpha = exp(-dt / tau) gives ln(alpha) = -dt / tau, "
                    "so tau = -dt / ln(alpha): dt divided by the logarithm, not multiplied by it",
    "alpha_approx": "that is only the first-order approximation of alpha, right while dt is much shorter than tau "
                    "(tau / (tau + dt) and 1 - dt / tau both are): the exercise asks for the exact weight, alpha = "
                    "exp(-dt / tau), the decay of a first-order low-pass over one step",
}

#: What each exercise returns, in which unit (said when a constant factor is off).
RETURNS = {
    "accel_to_mps2": "the acceleration in m/s², shape (N, 3)",
    "gyro_to_rads": "the body rates [wx, wy, wz] in rad/s, shape (N, 3)",
    "roll_pitch": "[roll, pitch] in radians, shape (N, 2)",
    "gravity_in_body": "world up in the body frame, a unit vector (no unit), shape (N, 3)",
    "complementary_step": "the blended up direction h_next (no unit, about length 1), shape (3,)",
    "alpha_from_tau": "alpha, the gyro's weight (no unit, between 0 and 1)",
    "tau_from_alpha": "tau, the time constant in seconds",
}
