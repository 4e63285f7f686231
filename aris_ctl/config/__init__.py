"""Configuration: YAML files validated by pydantic, with units, converted to SI at load."""

from .loader import config_meta, load_config, parse_config, read_yaml, require_config
from .schema import ArisConfig, Config, MimConfig, frame_matrix

__all__ = ["ArisConfig", "Config", "MimConfig", "config_meta", "frame_matrix", "load_config",
           "parse_config", "read_yaml", "require_config"]
