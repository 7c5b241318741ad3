// placeholder: filled in by the filter work (issue 5)
