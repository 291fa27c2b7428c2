"""The whole configuration: one frozen struct per section, in document order."""

from dataclasses import dataclass, field

from hil.config.schema import (AircraftConfig, BoardConfig, CopilotConfig, CriteriaConfig, FirmwareConfig,
                               GpsConfig, IrConfig, ModelConfig, OutputConfig, PressureConfig, ScenarioConfig,
                               WindConfig)
from hil.config.windows import FaultsConfig, PilotConfig

@dataclass(frozen=True)
class BenchConfig:
    """A validated bench configuration, one frozen struct per section."""

    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    aircraft: AircraftConfig = field(default_factory=AircraftConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    gps: GpsConfig = field(default_factory=GpsConfig)
    ir: IrConfig = field(default_factory=IrConfig)
    pressure: PressureConfig = field(default_factory=PressureConfig)
    copilot: CopilotConfig = field(default_factory=CopilotConfig)
    board: BoardConfig = field(default_factory=BoardConfig)
    firmware: FirmwareConfig = field(default_factory=FirmwareConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    pilot: PilotConfig = field(default_factory=PilotConfig)
    criteria: CriteriaConfig = field(default_factory=CriteriaConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    #: Where the configuration came from (file name), for messages; not part of equality.
    source: str = field(default="", compare=False)


#: Section name -> struct, in document order.
SECTIONS: dict[str, type] = {
    "scenario": ScenarioConfig, "aircraft": AircraftConfig, "wind": WindConfig, "gps": GpsConfig,
    "ir": IrConfig, "pressure": PressureConfig, "copilot": CopilotConfig, "board": BoardConfig,
    "firmware": FirmwareConfig, "model": ModelConfig, "pilot": PilotConfig, "criteria": CriteriaConfig,
    "output": OutputConfig,
    "faults": FaultsConfig,
}
