"""Human demonstrations: readers (Motive CSV, C3D), the MCAP log, tagging, contact stages,
retargeting, the synthetic demonstration, and what is inferred from the rests (offsets,
obstacles, a scenario). Import from the submodules."""
__all__ = ["model", "motive_csv", "c3d_io", "mcap_log", "tagging", "stages", "retarget", "synth", "io", "rests",
           "obstacles", "autoscenario"]
