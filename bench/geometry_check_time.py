"""How long regenerate's model check of a geometry takes (median of 21, after one warm-up
that imports CasADi). Part of `make bench`."""
import statistics
import time

from gantrytau.model.geometry import load_geometry
from gantrytau.derive.geometry_check import check_geometry_model


def main() -> None:
    geometry = load_geometry()
    check_geometry_model(geometry)
    times = []
    for _ in range(21):
        start = time.perf_counter()
        check_geometry_model(geometry)
        times.append(time.perf_counter() - start)
    print(f"geometry model check: median {1e3 * statistics.median(times):.1f} ms, best {1e3 * min(times):.1f} ms")


if __name__ == "__main__":
    main()
