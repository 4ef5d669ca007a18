# malformed: a lone comma (yaml-cpp 0.7 LoadAll never returned on it)
,
