"""The machine's dynamics (issue 28): inverse dynamics at a pose (inverse.py), assembled from the
generated kernels of gantrytau/derive/dynamics_expressions.py."""
