"""What every scene.xml must be, whatever the plan files it was built from say."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import mujoco
import pytest

FILE_ATTRIBUTES = ("file", "meshdir", "texturedir", "assetdir")


def _own_roots() -> list[Path]:
    """Where a scene may take files from: knotloom's own assets and the robot
    model packages (the Panda's meshes)."""
    from knotloom.robots.panda import description_dir

    return [Path(str(resources.files("knotloom").joinpath("robots", "assets"))), description_dir()]


@pytest.fixture(scope="session")
def checked_mjcf() -> Callable[[str], mujoco.MjModel]:
    """``checked_mjcf(xml)``: asserts that the MJCF opens no ``<include>`` and
    names no file outside :func:`_own_roots`, and returns it compiled."""
    roots = [r.resolve() for r in _own_roots()]

    def check(xml: str) -> mujoco.MjModel:
        root = ET.fromstring(xml)
        assert root.tag == "mujoco"
        assert not list(root.iter("include"))
        for element in root.iter():
            for key, value in element.attrib.items():
                if key in FILE_ATTRIBUTES:
                    assert any(Path(value).resolve().is_relative_to(r) for r in roots), value
        return mujoco.MjModel.from_xml_string(xml)

    return check
