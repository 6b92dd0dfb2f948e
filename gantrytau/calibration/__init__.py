"""Kinematic calibration of the machine as built (docs/guides/calibration.md).

From encoder readings and laser-tracker measurements of the TCP to a calibrated geometry file:

    parameters.py       the error model's parameters: offsets, lengths, track tilts, encoder
                        offsets and the tracker's frame, named, with their nominal values
    model.py            forward kinematics and the identification Jacobian with the parameters
                        as run-time inputs (the generated identification kernel)
    measurements.py     the tracker CSV (q1..q5, x, y, z)
    identifiability.py  which parameters the poses determine, and the observability index
    estimate.py         robust Levenberg-Marquardt, covariances, residuals
    design.py           measurement poses that maximise the observability index
    simulate.py         a simulated campaign: a machine with errors, measured with noise
    output.py           the calibrated geometry file, the report and the residual plot
"""
