"""Candidate fits on a Dask cluster (`hydro calibrate --scheduler ADDRESS`).

A job is plain values (jobs.Job); each worker loads the circuit and the measured files itself,
from the same paths (hydrolib.analyses.cluster), and runs the same `run_job` as this machine's threads: a
calibration on the cluster selects the same effects with the same numbers.
"""
from __future__ import annotations

from ..cluster import client, each_completed, release, task_paths, worker_experiments, worker_model
from .jobs import run_job


def remote_job(path: str, sets: tuple, data_files: tuple, job):
    return run_job(worker_model(path, sets), worker_experiments(path, sets, data_files), job)


class DaskJobs:
    """Each candidate's refit a task on the cluster at `address` (or a Client given directly)."""

    workers = None   # this machine's threads for what stays here (the held-out refits): every core

    def __init__(self, address, circuit_path, sets: dict | None, data_files):
        self.address, self.client = address, client(address)
        self.key = task_paths(circuit_path, sets, data_files)

    def close(self) -> None:
        release(self.client, self.address)

    def map(self, model, experiments, jobs, done) -> list:
        return each_completed(self.client, remote_job, jobs, *self.key, done=done)
