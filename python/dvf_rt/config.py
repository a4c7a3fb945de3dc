"""The built-in default scenario: the paper's beating-heart sphere experiment."""

DEFAULT_SCENARIO = {
    "surface": "sphere r = r0 + dr sin(w t)",
    "r0 [m]": 0.015,
    "dr [m]": 0.005,
    "w [rad/s]": 5.0,
    "k_p [1/s]": 10.0,
    "k_r [-]": 1.0,
    "c_r [rad/(s N m)]": 0.1,
    "c_p [m/(s N)]": 0.1,
    "haptic rate [Hz]": 1000.0,
    "controller rate [Hz]": 200.0,
}
