// placeholder: identification is being written
