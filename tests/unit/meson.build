# unit tests register here
