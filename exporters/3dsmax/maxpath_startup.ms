/*
maxpath_startup.ms -- loads maxpath_export.ms when 3ds Max starts, so that maxpathExport and
maxpathExportDialog are there in the Listener and in scripts. `maxpath exporter install` puts
this file in the user startup scripts folder and the exporter in scripts\maxpath. Loading the
exporter defines functions and does nothing else.
*/
(
    local f = (getDir #userScripts) + "\\maxpath\\maxpath_export.ms"
    if doesFileExist f then fileIn f
    else format "maxpath: % not found (run \"maxpath exporter install\" again)\n" f
)
