from typing import Sequence

import numpy as np
import numpy.typing as npt

def deadbeat(
    from_apex: Sequence[float], to_apex: Sequence[float], ground: float = 0.0
) -> npt.NDArray[np.float64]: ...
def return_map(
    apex: Sequence[float], u: Sequence[float], ground: float = 0.0
) -> npt.NDArray[np.float64]: ...
