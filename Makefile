# rsmgi: `make demo` sets everything up and renders; `make test` runs the whole suite.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-scalar lint format check-gl check-xvfb clean goldens docs-img

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev,reference,video,view,ray]'
	touch $(STAMP)

# EGL and a GL driver (Mesa's, or NVIDIA's) come from the system, not from pip.
GL_HINT := install them with 'sudo apt-get install libegl1 libgl1-mesa-dri libegl-mesa0' (Debian/Ubuntu)
check-gl:
	@$(PY) -c 'import ctypes; ctypes.CDLL("libEGL.so.1")' 2>/dev/null || { echo "missing libEGL.so.1: $(GL_HINT)"; exit 1; }
	@ls /usr/lib/*/dri/swrast_dri.so /usr/lib/dri/swrast_dri.so /usr/lib/*/libEGL_nvidia.so.0 2>/dev/null | grep -q . || { echo "missing Mesa's GL driver (swrast_dri.so) or NVIDIA's EGL: $(GL_HINT)"; exit 1; }

# The viewer's tests open real windows on a virtual X server (Debian's xvfb): installed
# here when it or its fonts are missing and apt-get can run (as root, like CI), else
# named. xfonts-base is only a Recommends of xvfb's server, but Xvfb exits without its
# default font 'fixed'.
XVFB_HINT := install it with 'sudo apt-get install xvfb xauth xfonts-base' (Debian/Ubuntu)
XFONTS := /etc/X11/fonts/misc/xfonts-base.alias
check-xvfb:
	@{ command -v Xvfb >/dev/null && [ -e $(XFONTS) ]; } || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && \
	  echo "installing Debian's xvfb for the viewer tests" && apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq xvfb xauth xfonts-base >/dev/null; } || \
	  { echo "missing Xvfb or its fonts (the viewer tests open windows on it): $(XVFB_HINT)"; exit 1; }

demo: $(STAMP) check-gl
	@mkdir -p out
	$(BIN)/rsmgi render --scene spheres --width 640 --height 480 --vpls 1024 --out out/spheres.png
	$(BIN)/rsmgi render --scene spheres --width 640 --height 480 --vpls 1024 --side-by-side --out out/spheres-direct-vs-gi.png

test: $(STAMP) check-gl check-xvfb
	$(BIN)/ruff check src tests bench
	$(BIN)/ruff format --check src tests bench
	$(BIN)/pytest -q

# The path-tracer tests on Mitsuba's portable scalar_rgb variant (.ci/run runs this too).
# Nothing needs the fast llvm_ad_rgb variant; it is used where Debian's libllvm19 (or
# another working libLLVM) is installed, and every result names the variant it used.
test-scalar: $(STAMP) check-gl
	RSMGI_MITSUBA_VARIANT=scalar_rgb $(BIN)/pytest -q -m mitsuba

# Rewrite the golden images after an intended change of the picture (review the diff!).
goldens: $(STAMP) check-gl
	RSMGI_UPDATE_GOLDENS=1 $(BIN)/pytest -q tests/test_golden.py

# The README's pictures.
docs-img: $(STAMP) check-gl check-xvfb
	$(BIN)/rsmgi render --scene spheres --width 480 --height 360 --side-by-side --out docs/img/spheres-direct-vs-gi.png
	$(BIN)/rsmgi render --scene cornell --width 480 --height 360 --side-by-side --out docs/img/cornell-direct-vs-gi.png
	$(BIN)/rsmgi render --scene wall --width 480 --height 360 --side-by-side --out docs/img/wall-direct-vs-gi.png
	$(BIN)/rsmgi render --scene spheres --width 480 --height 360 --vpls 256 --view vpls --out docs/img/spheres-vpls.png
	$(BIN)/rsmgi render --scene room --width 480 --height 360 --visibility ism --side-by-side --out docs/img/room-direct-vs-gi.png
	xvfb-run -a $(BIN)/rsmgi view room --vpls 256 --script docs/viewer.toml --size 1280x720 --screenshot docs/img/viewer.png

lint: $(STAMP)
	$(BIN)/ruff check src tests bench

format: $(STAMP)
	$(BIN)/ruff format src tests bench

clean:
	rm -rf $(VENV) out tests/failures
