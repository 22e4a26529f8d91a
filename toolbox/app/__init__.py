"""The application: scenario files (scenario.py), the `climb run` pipeline (pipeline.py), reports
and checks of a run's files (report.py), sweeps (sweep.py), exports for other planners (export.py).

Nothing is imported here."""
__all__ = ['scenario', 'pipeline', 'report', 'sweep', 'export']
