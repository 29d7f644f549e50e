"""SITL validation jobs: fly a stored show with the whole fleet in simulation before it may fly on water.

A job runs the vessel agent's own simulator (``wow_vessel.sim.fleet.run``: the real EKF, MPC and show
player on simulated hulls, waves, wind and sensors) in worker processes, one job at a time (it takes every
core it is given). Its verdict, the largest ground-truth deviation of any vessel and the closest approach of
any two hulls against the limits, is stored with the show in the show store, where preflight reads it.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import secrets
from collections.abc import AsyncIterator, Awaitable, Callable
from datetime import datetime

from wow_kit.app import ServiceHook
from wow_kit.context import ServiceContext
from wow_kit.problems import ProblemError
from wow_proto.flight import Verdict
from wow_proto.flight import verdict as flight_verdict
from wow_proto.operator import SimJob, SimJobRequest
from wow_proto.show_sampler import Show
from wow_proto.store import SimValidation, SimVesselScore
from wow_vessel.sim.fleet import SimReport, SimSpec, run
from wow_vessel.sim.scenario import SCENARIOS

from wow_operator.live import LiveBook
from wow_operator.settings import OperatorSettings
from wow_operator.shore import Shore

log = logging.getLogger(__name__)
JOB_TTL_S = 7 * 24 * 3600


def verdict(
    report: SimReport,
    req: SimJobRequest,
    min_separation_m: float,
    ran_at: datetime,
    planned: Verdict | None = None,
) -> SimValidation:
    """Pure: the SITL report against the limits, and the show's own verdict on its flown curve (a show
    that breaks its limits does not pass however well the simulated hulls flew it)."""
    reasons = [] if planned is None else [f"show: {p}" for p in planned.problems]
    if report.max_pos_err_m > req.max_deviation_m:
        reasons.append(f"max deviation {report.max_pos_err_m:.2f} m > {req.max_deviation_m:.2f} m")
    closest_m = report.min_separation_m  # None: one vessel, no one to pass
    if closest_m is not None and closest_m < min_separation_m:
        reasons.append(f"min separation {closest_m:.2f} m < {min_separation_m:.2f} m")
    return SimValidation(
        scenario=report.scenario,
        seed=req.seed,
        vessels=report.vessels,
        show_s=report.show_s,
        pos_rmse_m=report.pos_rmse_m,
        heading_rmse_deg=report.heading_rmse_deg,
        max_deviation_m=report.max_pos_err_m,
        min_separation_m=closest_m,
        max_deviation_limit_m=req.max_deviation_m,
        min_separation_limit_m=min_separation_m,
        passed=not reasons,
        reasons=reasons,
        ran_at=ran_at,
        wall_s=report.wall_s,
        planned=None if planned is None else planned.figures,
        per_vessel=[
            SimVesselScore(vessel_id=s.vessel_id, pos_rmse_m=s.pos_rmse_m, max_pos_err_m=s.max_pos_err_m)
            for s in report.per_vessel
        ],
    )


class SimJobs:
    def __init__(self, ctx: ServiceContext, settings: OperatorSettings, shore: Shore) -> None:
        self.ctx, self.settings, self.shore = ctx, settings, shore
        self._one_at_a_time = asyncio.Semaphore(1)
        self._tasks: set[asyncio.Task[None]] = set()
        self._done: dict[str, asyncio.Event] = {}
        self.on_end: Callable[[SimJob], Awaitable[None]] | None = None
        """Told of every job that ends (done or failed): the Live panel's log hears of it from here."""

    def _key(self, job_id: str) -> str:
        return self.settings.redis_key("simjob", job_id)

    async def submit(self, req: SimJobRequest) -> SimJob:
        if req.scenario not in SCENARIOS:
            raise ProblemError(422, "Unknown scenario", f"{req.scenario!r}; one of {', '.join(SCENARIOS)}")
        await self.shore.stored_show(req.content_hash)  # 404 now, not in the background
        job = SimJob(job_id=secrets.token_hex(8), request=req, state="queued")
        await self._save(job)
        self._done[job.job_id] = asyncio.Event()
        task = asyncio.create_task(self._run(job))
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)
        return job

    async def get(self, job_id: str, wait_s: float = 0.0) -> SimJob:
        done = self._done.get(job_id)
        if done is not None and wait_s > 0:
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(done.wait(), wait_s)
        raw = await self.ctx.require_redis().get(self._key(job_id))
        if raw is None:
            raise ProblemError(404, "No such job", f"no SITL job {job_id}")
        return SimJob.model_validate_json(raw)

    async def _save(self, job: SimJob) -> None:
        await self.ctx.require_redis().set(self._key(job.job_id), job.to_json_bytes(), ex=JOB_TTL_S)

    async def _run(self, job: SimJob) -> None:
        try:
            async with self._one_at_a_time:
                await self._save(job.model_copy(update={"state": "running"}))
                result = await self._fly(job.request)
            ended = job.model_copy(update={"state": "done", "result": result})
        except Exception as exc:  # a failed job is a result too: the operator must see why
            log.exception("SITL job %s failed", job.job_id)
            ended = job.model_copy(update={"state": "failed", "error": str(exc)[:2000]})
        try:
            await self._save(ended)
            if self.on_end is not None:
                await self.on_end(ended)
        except Exception:  # Redis gone: the job's record is lost, the operator asks again
            log.exception("SITL job %s: could not record its end", job.job_id)
        finally:
            self._done.pop(job.job_id, asyncio.Event()).set()

    async def _fly(self, req: SimJobRequest) -> SimValidation:
        stored = await self.shore.stored_show(req.content_hash)
        raw = await self.shore.show_file(req.content_hash)
        project = await self.shore.project(stored.project_id, stored.project_revision)
        separation = req.min_separation_m or project.fleet.separation_m
        spec = SimSpec(
            vessels=project.fleet.vessel_count,
            scenario=req.scenario,
            seed=req.seed,
            workers=self.settings.sim_workers,  # always worker processes: the event loop stays free
            nice=10,
        )
        planned = await asyncio.to_thread(lambda: flight_verdict(Show.from_bytes(raw)))
        report = await asyncio.to_thread(run, spec, raw)
        result = verdict(report, req, separation, self.ctx.clock.utc_now(), planned)
        await self.shore.put_sim(req.content_hash, result)
        return result

    async def close(self) -> None:
        for t in list(self._tasks):
            t.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)


def lifespan_hook() -> ServiceHook:
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        shore = ctx.extras["shore"]
        assert isinstance(shore, Shore)
        jobs = SimJobs(ctx, shore.settings, shore)
        book = ctx.extras["live"]
        assert isinstance(book, LiveBook)
        jobs.on_end = book.sim_ended
        ctx.extras["simjobs"] = jobs
        try:
            yield
        finally:
            await jobs.close()

    return hook
