# Typing for the private C module dynrough._core (positional, checked by the Python layer).
import numpy as np
from numpy.typing import NDArray

__version__: str

class DynroughError(ValueError): ...
class DynroughWarning(UserWarning): ...

def _strerror(status: int, /) -> str: ...
def _fftw_version() -> str: ...
def _fft_cleanup() -> None: ...

def _detrend(z: NDArray[np.float64], kind: int, /) -> NDArray[np.float64]: ...
# @@road-stubs@@


# @@vehicle-stubs@@


# @@pavement-stubs@@


# @@coupling-stubs@@
