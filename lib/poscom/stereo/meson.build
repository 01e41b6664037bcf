# Sources of this area; each file is one idea.
poscom_sources += files(
)
