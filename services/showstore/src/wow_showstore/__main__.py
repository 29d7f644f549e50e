from wow_kit.serve import serve

from wow_showstore.app import create_app
from wow_showstore.settings import ShowstoreSettings

serve(create_app, ShowstoreSettings)  # type: ignore[arg-type]
