from wow_kit.serve import serve

from wow_planner.app import create_app
from wow_planner.settings import PlannerSettings

serve(create_app, PlannerSettings)  # type: ignore[arg-type]
