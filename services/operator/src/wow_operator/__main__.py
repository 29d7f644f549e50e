from wow_kit.serve import serve

from wow_operator.app import create_app
from wow_operator.settings import OperatorSettings

serve(create_app, OperatorSettings)  # type: ignore[arg-type]
