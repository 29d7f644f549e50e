"""The operator's neighbours over REST: the show store (shows, projects, SITL reports) and telemetry.

Every answer is parsed into its proto model; a neighbour that is down or answers badly becomes a 503 or
404 problem here, never a half-finished flow.
"""

from __future__ import annotations

from typing import TypeVar

import httpx
from pydantic import BaseModel
from wow_kit.auth import CAP_PARAM, link_key, mint_capability, service_auth
from wow_kit.problems import ProblemError
from wow_proto.fleet import ActiveShow, FleetView
from wow_proto.project import Project
from wow_proto.store import SimValidation, StoredShow

from wow_operator.settings import OperatorSettings

M = TypeVar("M", bound=BaseModel)
VESSEL_LINK_S = 900.0
"""How long a boat's show link stays valid [s]: the fetch starts at once, over LTE at worst."""


class Shore:
    def __init__(self, settings: OperatorSettings, client: httpx.AsyncClient) -> None:
        self.settings, self.client = settings, client
        self.showstore = settings.showstore_url.rstrip("/")
        self.telemetry = settings.telemetry_url.rstrip("/")
        self._auth = service_auth(settings)

    def show_url_for_vessels(self, content_hash: str, now_unix_s: float) -> str:
        """The show file's URL with a capability for it alone, valid VESSEL_LINK_S: a boat holds no API
        token, and the link opens nothing else."""
        base = (self.settings.showstore_public_url or self.settings.showstore_url).rstrip("/")
        path = f"/v1/shows/{content_hash}/file"
        key = link_key(self.settings.signing_key.get_secret_value())
        cap = mint_capability(path, key, int(now_unix_s + VESSEL_LINK_S))
        return f"{base}{path}?{CAP_PARAM}={cap}"

    async def _send(
        self, method: str, url: str, body: BaseModel | None = None, auth: dict[str, str] | None = None
    ) -> httpx.Response:
        try:
            resp = await self.client.request(
                method,
                url,
                content=body.model_dump_json() if body is not None else None,
                headers={**(auth or self._auth), "Content-Type": "application/json"},
            )
        except httpx.HTTPError as exc:
            raise ProblemError(503, "Neighbour unreachable", f"{method} {url}: {exc}") from exc
        if resp.status_code == 404:
            raise ProblemError(404, "Not found", f"{url} is not there")
        if resp.status_code >= 400:
            raise ProblemError(
                502, "Neighbour failed", f"{method} {url}: {resp.status_code} {resp.text[:300]}"
            )
        return resp

    async def _get(self, url: str, model: type[M]) -> M:
        return model.model_validate_json((await self._send("GET", url)).content)

    async def stored_show(self, content_hash: str) -> StoredShow:
        return await self._get(f"{self.showstore}/v1/shows/{content_hash}", StoredShow)

    async def show_file(self, content_hash: str) -> bytes:
        return (await self._send("GET", f"{self.showstore}/v1/shows/{content_hash}/file")).content

    async def project(self, project_id: str, revision: int) -> Project:
        return await self._get(f"{self.showstore}/v1/projects/{project_id}/revisions/{revision}", Project)

    async def put_sim(self, content_hash: str, sim: SimValidation) -> StoredShow:
        """Only the sim role may write a verdict: this process holds that token for its SITL worker."""
        sim_token = self.settings.sim_token
        if sim_token is None:
            raise ProblemError(
                503, "No SITL credential", "the operator has no sim_token to store verdicts with"
            )
        auth = {"Authorization": f"Bearer {sim_token.get_secret_value()}"}
        resp = await self._send("PUT", f"{self.showstore}/v1/shows/{content_hash}/sim", sim, auth)
        return StoredShow.model_validate_json(resp.content)

    async def fleet(self) -> FleetView:
        return await self._get(f"{self.telemetry}/v1/fleet", FleetView)

    async def set_active_show(self, active: ActiveShow) -> None:
        await self._send("PUT", f"{self.telemetry}/v1/active-show", active)


def online_vessels(fleet: FleetView) -> list[str]:
    """Vessels whose retained status is online (or that send telemetry with no status yet)."""
    return [
        v.vessel_id
        for v in fleet.vessels
        if (v.status is not None and v.status.availability == "online")
        or (v.status is None and v.telemetry is not None)
    ]
