"""Exceptions of hev_env."""


class ConfigError(ValueError):
    """A vehicle file, override or other configuration value is wrong.

    The message names the file, the key, the value and what is allowed.
    """
