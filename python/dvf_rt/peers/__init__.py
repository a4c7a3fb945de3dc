"""The daemon's LCM peers: environment generator, virtual device, logger, arm/disarm requests."""
