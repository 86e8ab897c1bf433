"""rlbench: PPO and SAC on MuJoCo-MJX Hopper and HalfCheetah, every seed in one XLA program."""

import os as _os
import sys as _sys

__version__ = "0.2.0"  # the one version number: pyproject.toml reads it from here


def register(name: str, config: type, module: str, **options):
    """Add an algorithm to rlbench's registry from a package of one's own (``algo=NAME`` then
    trains, checks, films and reports it): ``rlbench.config.register``, whose docstring and
    docs/extending.md say what ``module`` must provide."""
    from rlbench.config import register as _register

    return _register(name, config, module, **options)


def _configs_from_a_source_checkout() -> None:
    """Make ``rlbench.configs`` importable when rlbench runs from a source checkout on PYTHONPATH,
    uninstalled (as on a GPU host): the configuration files are the top-level ``configs/`` folder,
    which an install (wheel or editable) maps to the package ``rlbench.configs``."""
    import importlib.util

    here = _os.path.dirname(_os.path.abspath(__file__))
    source = _os.path.join(_os.path.dirname(here), "configs")
    init = _os.path.join(source, "__init__.py")
    if _os.path.isdir(_os.path.join(here, "configs")) or not _os.path.isfile(init):
        return  # an installed wheel ships rlbench/configs/; elsewhere there is nothing to map
    if importlib.util.find_spec("rlbench.configs") is not None:
        return  # an editable install maps it already
    spec = importlib.util.spec_from_file_location(
        "rlbench.configs", init, submodule_search_locations=[source]
    )
    module = importlib.util.module_from_spec(spec)
    _sys.modules["rlbench.configs"] = module
    spec.loader.exec_module(module)
    _sys.modules[__name__].configs = module  # as the import system does for a subpackage


_configs_from_a_source_checkout()

# Where modules of earlier releases now live: ``import rlbench.buffer`` (a plugin written
# against them, docs/extending.md's names) gets the module itself, imported at first use.
MOVED = {
    "rlbench.ops": "rlbench.core.ops",
    "rlbench.normalize": "rlbench.core.normalize",
    "rlbench.buffer": "rlbench.core.buffer",
    "rlbench.networks": "rlbench.core.networks",
    "rlbench.parallel": "rlbench.core.parallel",
    "rlbench.checks": "rlbench.config.checks",
    "rlbench.cli": "rlbench.config.hydra",
    "rlbench.sweep": "rlbench.training.trials",
    "rlbench.programs": "rlbench.training.programs",
    "rlbench.driver": "rlbench.training.driver",
    "rlbench.results": "rlbench.storage.results",
    "rlbench.checkpoint": "rlbench.storage.checkpoint",
    "rlbench.provenance": "rlbench.storage.provenance",
    "rlbench.console": "rlbench.runtime.console",
    "rlbench.algos.sac_learner": "rlbench.algos.sac.learner",
}


class _Moved:
    """A meta-path finder that answers an old module name with its new module (the same
    object under both names)."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        if name not in MOVED:
            return None
        import importlib
        import importlib.util

        module = importlib.import_module(MOVED[name])
        return importlib.util.spec_from_loader(name, _Moved(module))

    def __init__(self, module=None):
        self._module = module

    def create_module(self, spec):
        return self._module

    def exec_module(self, module):
        pass


_sys.meta_path.append(_Moved)

from rlbench.runtime import blas_threads as _blas_threads  # noqa: E402  before jaxlib loads LAPACK

_blas_threads.limit()

from rlbench.runtime import rendering as _rendering  # noqa: E402  before anything imports MuJoCo

_rendering.choose_default()
