// placeholder: tuning is being written
