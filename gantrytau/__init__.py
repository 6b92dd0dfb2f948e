"""gantry-tau codegen: verified, reproducible kinematics of the 5-DoF Gantry-Tau."""
