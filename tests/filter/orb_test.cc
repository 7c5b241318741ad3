// placeholder: tests arrive with the filter work (issue 5)
