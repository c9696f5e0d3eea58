"""The models the pipeline derives, in the order they are generated."""

from derive.declaration import Model
from derive.models.half_car_2dof import MODEL as HALF_CAR_2DOF
from derive.models.half_car_4dof import MODEL as HALF_CAR_4DOF
from derive.models.quarter_car_1dof import MODEL as QUARTER_CAR_1DOF
from derive.models.quarter_car_2dof import MODEL as QUARTER_CAR_2DOF
from derive.models.quarter_car_3dof import MODEL as QUARTER_CAR_3DOF

MODELS: tuple[Model, ...] = (
    HALF_CAR_2DOF,
    QUARTER_CAR_1DOF,
    QUARTER_CAR_2DOF,
    HALF_CAR_4DOF,
    QUARTER_CAR_3DOF,
)
