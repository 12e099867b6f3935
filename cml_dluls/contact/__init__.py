"""Contact models: asperity contact (GW, elastic-plastic), bulk impact, surface forces."""
