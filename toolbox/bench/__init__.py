"""Benchmarks (``climb bench ...``). Numbers go to docs/performance.md, never into timed tests."""
__all__ = ["machine_info"]


def machine_info() -> dict:
    import os
    import platform

    info = {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count()}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        import casadi
        import pinocchio

        info["casadi"] = casadi.__version__
        info["pinocchio"] = pinocchio.__version__
    except ImportError:
        pass
    return info
