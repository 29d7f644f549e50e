from wow_kit.serve import serve

from wow_audio.app import create_app
from wow_audio.settings import AudioSettings

serve(create_app, AudioSettings)  # type: ignore[arg-type]
