"""The bench configuration: ``bench.toml``, its model, the layers over it, validation.

The package, by module:

* :mod:`~hil.config.schema`, :mod:`~hil.config.windows`, :mod:`~hil.config.sections`:
  the model, one msgspec struct per section (``SECTIONS``, :class:`BenchConfig`);
* :mod:`~hil.config.keys`: the model read back (:func:`keys_of`, :func:`range_text`);
* :mod:`~hil.config.layers`: the layers laid over a bench file (scenario files,
  ``--set``, sweep values, pytest markers, ``hil_run(set=...)``) and their provenance,
  which names the layer of a bad value (:class:`ConfigError`);
* :mod:`~hil.config.loading`: :func:`load_config`, :func:`loads_config`;
* :mod:`~hil.config.checks`: checks across keys, :func:`config_warnings`;
* :mod:`~hil.config.tomltext`: the one writer of values as TOML (:func:`toml_value`,
  :func:`to_toml`);
* :mod:`~hil.config.docs` and :mod:`~hil.config.cli`: the key reference of
  ``docs/configuration.md`` (``python -m hil.config --write-doc docs/configuration.md``).

Components get their parameters from :mod:`hil.compose`.
"""

from hil.config.checks import config_warnings, firmware_differs_from_listing
from hil.config.docs import DOC_BEGIN, DOC_END, doc_with_reference, _md, reference_markdown
from hil.config.keys import Key, keys_of, phrase, range_text
from hil.config.layers import ConfigError, Layer, Provenance, read_layer, set_layer, value_layer
from hil.config.loading import build_config, default_config, load_config, loads_config
from hil.config.schema import (ANALOG_RAIL_V, C_INT_MAX, C_INT_MIN, FIRMWARE_MAX_WAYPOINTS, FLT_MAX,
                               LISTING_UART0_BAUD, LOCAL_AREA_M, MAX_DURATION_S, MAX_STEP_HZ, START_OFFSET_WARN_M,
                               STANDARD_BAUDS, WIND_CHANGE_MAX_MPS, WIND_DOWN_MAX_MPS, WIND_MAX_MPS, AircraftConfig,
                               BoardConfig, CopilotConfig, CriteriaConfig, FirmwareConfig, GpsConfig, IrConfig,
                               ModelConfig, OutputConfig, Points, PressureConfig, Receiver, ScenarioConfig,
                               WindConfig, c_float, c_int, key)
from hil.config.sections import SECTIONS, BenchConfig
from hil.config.tomltext import shown, to_toml, toml_value
from hil.config.windows import (BoardReset, FaultsConfig, GpsDropout, GpsGlitch, GpsLatency, GpsLeapSecond,
                                GpsNoise, GpsSatellites, GpsSentenceSet, GpsTimeDecimals, GpsTimeJump, IrBias,
                                IrNoise, IrVmax, PilotConfig, PilotOverride, PilotStick, PilotSwitchGlitch,
                                UartCut, UartGarbage, WindGust, WindStep)

__all__ = [
    "ANALOG_RAIL_V", "C_INT_MAX", "C_INT_MIN", "DOC_BEGIN", "DOC_END", "FIRMWARE_MAX_WAYPOINTS", "FLT_MAX",
    "LISTING_UART0_BAUD", "LOCAL_AREA_M", "MAX_DURATION_S", "MAX_STEP_HZ", "SECTIONS", "STANDARD_BAUDS",
    "START_OFFSET_WARN_M", "WIND_CHANGE_MAX_MPS", "WIND_DOWN_MAX_MPS", "WIND_MAX_MPS",
    "AircraftConfig", "BenchConfig", "BoardConfig", "BoardReset", "ConfigError", "CopilotConfig", "CriteriaConfig",
    "FaultsConfig", "FirmwareConfig", "GpsConfig", "GpsDropout", "GpsGlitch", "GpsLatency", "GpsLeapSecond",
    "GpsNoise", "GpsSatellites", "GpsSentenceSet", "GpsTimeDecimals", "GpsTimeJump", "IrBias", "IrConfig", "IrNoise",
    "IrVmax", "Key", "Layer", "ModelConfig", "OutputConfig", "PilotConfig", "PilotOverride", "PilotStick",
    "PilotSwitchGlitch", "Points", "PressureConfig", "Provenance", "Receiver", "ScenarioConfig", "UartCut",
    "UartGarbage", "WindConfig", "WindGust", "WindStep",
    "doc_with_reference", "_md", "build_config", "c_float", "c_int", "config_warnings", "default_config",
    "firmware_differs_from_listing", "key", "keys_of", "load_config", "loads_config", "phrase", "range_text",
    "read_layer", "reference_markdown", "set_layer", "shown", "to_toml", "toml_value", "value_layer",
]
