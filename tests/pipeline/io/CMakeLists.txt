cs_add_test(annotations_test SOURCES annotations_test.cpp
            LIBS cs_annotations nlohmann_json::nlohmann_json)
cs_add_test(polygon_test SOURCES polygon_test.cpp LIBS cs_annotations)
