"""Cost of exact gradients: value alone, value + gradient of 7 parameters, central differences.

Prints old (value alone, ``comfort``) and new (value + gradient) side by side, with
the ratio, for a new vehicle at 13 speeds (one optimiser step) and one vehicle at
1000 speeds; central differences (15 evaluations) for reference.
"""

import time

import numpy as np

from railss.ride.comfort_index import comfort
from railss.vehicle.params import Vehicle

NAMES = ["k_zc", "c_zc", "k_thc", "k_zb", "c_zb", "c_thc", "c_xc"]


def best(fn, repeat):
    times = []
    for i in range(repeat):
        t = time.perf_counter()
        fn(i)
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    comfort(None, 200.0, gradient=NAMES)  # warm-up (imports)
    for n, repeat in ((13, 20), (1000, 5)):
        speeds = np.linspace(60, 300, n)

        def vehicle(i, n=n):
            return Vehicle(k_zc=6e5 * (1 + 1e-3 * (i + 1) + n * 1e-6))

        value = best(lambda i, s=speeds: comfort(vehicle(i), s), repeat)
        grad = best(lambda i, s=speeds: comfort(vehicle(i), s, gradient=NAMES), repeat)
        fd = 2 * len(NAMES) * value + value
        print(
            f"{n:5d} speeds: value {value * 1e3:8.2f} ms | value + gradient(7) "
            f"{grad * 1e3:8.2f} ms | ratio {grad / value:5.2f} | central differences "
            f"~{fd * 1e3:8.2f} ms ({fd / value:.0f}x)"
        )


if __name__ == "__main__":
    main()
