"""Content-Disposition for names users type: always a valid header, and the name comes back whole."""

from __future__ import annotations

import re
from urllib.parse import unquote

from hypothesis import given
from hypothesis import strategies as st
from wow_kit.download import attachment


@given(st.text(max_size=60))
def test_any_name_makes_a_latin1_header_that_gives_the_name_back(name: str) -> None:
    value = attachment(name)["Content-Disposition"]
    value.encode("latin-1")  # what Starlette sends a header as
    assert "\r" not in value and "\n" not in value
    plain = re.fullmatch(r'attachment; filename="([^"]*)"(?:; filename\*=UTF-8\'\'(\S+))?', value)
    assert plain is not None
    if plain[2] is not None:
        assert unquote(plain[2], errors="strict") == name
    else:
        assert plain[1] == (name or "download")


def test_a_plain_name_stays_as_it_is() -> None:
    assert attachment("Lake show.wowbundle.zip") == {
        "Content-Disposition": 'attachment; filename="Lake show.wowbundle.zip"'
    }
    value = attachment('Fête "de l\'eau" 🌊.zip')["Content-Disposition"]
    assert value.startswith("attachment; filename=\"F_te _de l_eau_ _.zip\"; filename*=UTF-8''F%C3%AAte")
