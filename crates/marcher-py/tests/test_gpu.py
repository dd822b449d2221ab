"""``render(device=...)``: the GPU back end from Python, on whatever adapter wgpu finds (in
CI Mesa's lavapipe)."""

import os
import subprocess
import sys

import numpy as np
import pytest

import marcher


@pytest.fixture(scope="module")
def julia(julia_path):
    return marcher.Scene.load(julia_path)


def test_device_gpu_draws_the_cpus_picture(julia):
    cpu = marcher.render(julia, width=64, height=48, aovs=True)
    gpu = marcher.render(julia, width=64, height=48, aovs=True, device="gpu")
    assert gpu["color"].shape == (48, 64, 3) and gpu["color"].dtype == np.float32
    hit_cpu, hit_gpu = np.isfinite(cpu["depth"]), np.isfinite(gpu["depth"])
    assert hit_cpu.sum() > 500
    assert (hit_cpu == hit_gpu).mean() >= 0.999
    both = hit_cpu & hit_gpu
    assert np.abs(cpu["color"][both] - gpu["color"][both]).mean() < 2e-3
    assert np.abs(cpu["normal"][both] - gpu["normal"][both]).max() < 0.05


def test_device_gpu_refuses_what_only_the_cpu_renders(julia, root):
    with pytest.raises(ValueError, match="regions"):
        marcher.render(julia, width=64, height=48, region=(0, 0, 8, 8), device="gpu")
    path = marcher.Scene.load(root / "scenes" / "julia_env_path.toml")
    with pytest.raises(ValueError, match="environment maps"):
        marcher.render(path, width=16, height=12, device="gpu")
    with pytest.raises(ValueError, match="auto, cpu or gpu"):
        marcher.render(julia, width=16, height=12, device="tpu")


def test_device_auto_without_an_adapter_gives_the_cpus_bits(julia_path, tmp_path):
    # In a process of its own: the adapters are looked for once per process, and the
    # Vulkan loader reads its driver list from the environment.
    code = (
        "import marcher, numpy as np, sys\n"
        f"s = marcher.Scene.load({str(julia_path)!r})\n"
        "a = marcher.render(s, width=32, height=24, device='auto')\n"
        "b = marcher.render(s, width=32, height=24)\n"
        "sys.exit(0 if np.array_equal(a, b) else 3)\n"
    )
    none = str(tmp_path / "no-such-icd.json")
    env = {"VK_ICD_FILENAMES": none, "VK_DRIVER_FILES": none, "WGPU_BACKEND": "vulkan"}
    r = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env}, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
