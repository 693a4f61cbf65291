"""Request and response models (pydantic only, no logic): ``common`` holds what every family of
operations shares, and each family has its own module."""
