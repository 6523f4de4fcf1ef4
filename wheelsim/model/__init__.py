"""Robot files -> validated :class:`Robot` (pydantic), and the safe YAML reading under them."""
